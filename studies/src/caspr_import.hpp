// `cdpr robot import --from caspr`: a CASPR model (the MATLAB toolbox darwinlau/CASPR, its
// data/model_config/models/<...>/ folders of XML files) converted into a robot file
// (docs/ROBOTS.md §Importing CASPR models). The XML is read with tinyxml2.
#pragma once

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace cdpr::cli {

/// A CASPR model the robot format cannot represent (several bodies, a joint with fewer than 6
/// degrees of freedom, a cable through more than two points, a pulley, too few cables...);
/// what() is the reason.
struct CasprRefusal : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The robot file, its fields in the order of docs/ROBOTS.md.
using Json = nlohmann::ordered_json;

/// The robot file's text: `j` indented by 2, each array of 3 numbers on one line.
std::string robot_file_text(const Json& j);

struct CasprImportOptions {
  std::string cable_set;  ///< cable set id; empty: the cables file's default_cable_set
  std::string name;       ///< robot name; empty: the model folder's name
  std::string origin;     ///< appended to the source field (e.g. repository and commit)
};

/// Reads the one *_bodies.xml and the one *_cables.xml of `model_dir` and returns the robot file
/// (validated by robot_from_json). Throws CasprRefusal for a model the format cannot represent
/// and std::runtime_error for a missing file or malformed XML.
Json import_caspr_model(const std::string& model_dir, const CasprImportOptions& opt);

}  // namespace cdpr::cli

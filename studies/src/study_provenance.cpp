// What made a study's outputs: the spec, the git commit, the library and compiler versions.
#include <ceres/version.h>

#include <Eigen/Core>
#include <string>

#include "cdpr/build_info.hpp"
#include "study_internal.hpp"

namespace cdpr::study::detail {

nlohmann::json provenance(const Spec& spec) {
  nlohmann::json manifest;
  manifest["study"] = spec.name;
  manifest["spec_file"] = spec.file;
  manifest["spec_hash"] = spec.hash;
  manifest["spec"] = spec.raw;
  // Every file the runs read, by content (README.md §Studies): what the tables belong to.
  manifest["inputs"] = journal_header(spec)["inputs"];
  manifest["git_commit"] = build_git_commit();
  manifest["libraries"] = {
      {"eigen", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) +
                    "." + std::to_string(EIGEN_MINOR_VERSION)},
      {"ceres", CERES_VERSION_STRING},
      {"nlohmann_json", std::to_string(NLOHMANN_JSON_VERSION_MAJOR) + "." +
                            std::to_string(NLOHMANN_JSON_VERSION_MINOR) + "." +
                            std::to_string(NLOHMANN_JSON_VERSION_PATCH)},
      {"compiler", __VERSION__},
      {"openmp", _OPENMP}};
  return manifest;
}

}  // namespace cdpr::study::detail

// What made a study's outputs: the spec, the git commit, the library and compiler versions.
#include <ceres/version.h>

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <stdexcept>
#include <string>

#include "cdpr/build_info.hpp"
#include "cdpr/io/atomic_file.hpp"
#include "cdpr/io/input_files.hpp"
#include "study_internal.hpp"

namespace cdpr::study::detail {

nlohmann::json provenance(const Spec& spec) {
  nlohmann::json manifest;
  manifest["study"] = spec.name;
  manifest["spec_file"] = spec.file;
  manifest["spec_hash"] = spec.hash;
  manifest["spec"] = spec.raw;
  // Every file the runs read, by content (docs/CLI.md, the study paragraphs): what the tables
  // belong to.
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

namespace {

namespace fs = std::filesystem;

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) throw std::runtime_error(path + ": cannot read file");
  return text;
}

// Replaces every string of `j` that names one of the inputs (relative to `base_dir`, as the
// scenario reader resolves it) by the name of its copy.
void point_at_copies(nlohmann::json& j, const std::string& base_dir,
                     const std::map<std::string, std::string>& copy_of_resolved) {
  if (j.is_object() || j.is_array()) {
    for (auto& v : j) point_at_copies(v, base_dir, copy_of_resolved);
  } else if (j.is_string()) {
    const std::string s = j.get<std::string>();
    if (s.empty() || s.size() > 4096) return;
    std::error_code ec;
    const fs::path p = fs::path(s).is_absolute() ? fs::path(s) : fs::path(base_dir) / s;
    const fs::path resolved = fs::canonical(p, ec);
    if (ec) return;
    const auto it = copy_of_resolved.find(resolved.string());
    if (it != copy_of_resolved.end()) j = it->second;
  }
}

}  // namespace

void write_inputs(const Spec& spec, const std::string& out) {
  // A folder that is self-contained for plotting (plots/common.py reads only it): a copy of each
  // input file, the base scenario naming those copies, and their index with the checksums.
  const std::string dir = out + "/inputs";
  fs::create_directories(dir);
  std::map<std::string, int> basename_count;
  for (const InputFile& f : spec.inputs) ++basename_count[fs::path(f.resolved).filename().string()];
  std::map<std::string, std::string> copy_of_resolved;
  nlohmann::json index = nlohmann::json::array();
  for (const InputFile& f : spec.inputs) {
    const std::string base = fs::path(f.resolved).filename().string();
    // Two inputs of one name (robots/a/robot.json, robots/b/robot.json) keep both.
    const std::string copy = basename_count[base] > 1 ? f.sha256.substr(0, 12) + "-" + base : base;
    std::string text = read_text_file(f.resolved);
    if (sha256_hex(text) != f.sha256)
      throw std::runtime_error(f.path + ": changed while the study was being set up (sha256 " +
                               f.sha256.substr(0, 12) + "... when checked, now " +
                               sha256_hex(text).substr(0, 12) + "...)");
    write_file_atomic(dir + "/" + copy, text);
    copy_of_resolved[f.resolved] = copy;
    index.push_back(
        {{"path", f.path}, {"resolved", f.resolved}, {"sha256", f.sha256}, {"copy", copy}});
  }
  nlohmann::json base = spec.raw.contains("base") ? spec.raw["base"] : nlohmann::json::object();
  point_at_copies(base, spec.base_dir, copy_of_resolved);
  write_file_atomic(dir + "/base.json", base.dump(2) + "\n");
  write_file_atomic(dir + "/inputs.json", index.dump(2) + "\n");
}

}  // namespace cdpr::study::detail

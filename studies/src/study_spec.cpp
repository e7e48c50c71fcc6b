// Study specs: loading, axis expansion into runs, and the per-run scenario check (schema in
// study.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "cdpr/io/json_view.hpp"
#include "cdpr/io/scenario_json.hpp"
#include "cdpr/studies/study.hpp"
#include "study_feasibility.hpp"
#include "study_internal.hpp"
#include "study_tables.hpp"

namespace cdpr::study {

namespace fs = std::filesystem;

std::string hash_text(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

namespace {

// Sets a dotted path in a JSON object, creating intermediate objects. A value {"delete": true}
// removes the field instead.
void set_path(nlohmann::json& root, const std::string& path, const nlohmann::json& value) {
  nlohmann::json* node = &root;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = path.find('.', start);
    const std::string key =
        path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (dot == std::string::npos) {
      if (value.is_object() && value.size() == 1 && value.contains("delete"))
        node->erase(key);
      else
        (*node)[key] = value;
      return;
    }
    if (!node->contains(key) || !(*node)[key].is_object()) (*node)[key] = nlohmann::json::object();
    node = &(*node)[key];
    start = dot + 1;
  }
}

std::vector<nlohmann::json> axis_values(const JsonView& a, const Spec& spec,
                                        const nlohmann::json& base) {
  std::vector<nlohmann::json> out;
  int sources = 0;
  for (const char* k : {"values", "linspace", "logspace", "workspace_samples"})
    sources += a.has(k) ? 1 : 0;
  if (sources != 1)
    a.fail("expected exactly one of \"values\", \"linspace\", \"logspace\", \"workspace_samples\"");
  if (a.has("values")) {
    const JsonView v = a.at("values");
    v.require_array();
    for (std::size_t i = 0; i < v.size(); ++i) out.push_back(v.raw()[i]);
  } else if (a.has("linspace") || a.has("logspace")) {
    const bool log = a.has("logspace");
    const auto n = a.numbers(log ? "logspace" : "linspace", 3);
    const double count = n[2];
    if (count < 1 || count != std::floor(count) || count > 1e6)
      a.fail_field(log ? "logspace" : "linspace",
                   "expected [start, stop, count] with an integer count in 1..1000000, got " +
                       format_shortest(count));
    const int c = static_cast<int>(count);
    // An integral linspace (e.g. seeds [1, 1000, 1000]) gives integers, so integer fields
    // such as seeds accept it.
    // Likewise a logspace of whole non-negative exponents (e.g. [0, 3, 4]: 1, 10, 100, 1000).
    const bool whole_steps = n[0] == std::floor(n[0]) && n[1] == std::floor(n[1]) &&
                             (c == 1 || std::fmod(n[1] - n[0], c - 1) == 0.0);
    const bool integral =
        whole_steps && (!log || (std::min(n[0], n[1]) >= 0 && std::max(n[0], n[1]) <= 18));
    for (int i = 0; i < c; ++i) {
      const double u = c == 1 ? 0.0 : static_cast<double>(i) / (c - 1);
      const double x = n[0] + u * (n[1] - n[0]);
      if (integral)
        out.push_back(static_cast<long>(std::llround(log ? std::pow(10.0, x) : x)));
      else
        out.push_back(log ? std::pow(10.0, x) : x);
    }
  } else {
    out = workspace_sample_values(a.at("workspace_samples"), spec.base_dir, base);
  }
  if (out.empty()) a.fail("empty axis: expected at least one value");
  return out;
}

}  // namespace

Spec load_spec(const std::string& path, bool validate, std::size_t max_runs) {
  Spec spec;
  spec.file = path;
  spec.raw = read_json_file(path);
  spec.hash = hash_text(spec.raw.dump());
  const fs::path p(path);
  spec.base_dir = p.has_parent_path() ? p.parent_path().string() : ".";
  const JsonView root(spec.raw, path);
  root.require_object();
  root.only_keys({"name", "description", "base", "axes", "logs", "claims", "report_notes"});
  spec.name = root.has("name") ? root.string("name") : p.stem().string();
  // The name is the default output folder cdpr-out/<name>: no "..", no separators.
  const bool name_ok = !spec.name.empty() && spec.name.size() <= 100 && spec.name[0] != '.' &&
                       spec.name.find_first_not_of(
                           "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                           "0123456789._-") == std::string::npos;
  if (!name_ok)
    root.fail_field("name",
                    "expected 1 to 100 of the characters A-Z a-z 0-9 . _ -, not starting with "
                    "'.', got \"" +
                        spec.name + "\"" + (root.has("name") ? "" : " (from the file name)"));
  const JsonView base = root.at("base");
  base.require_object();
  if (root.has("logs")) {
    const JsonView l = root.at("logs");
    l.only_keys({"controllers", "max_runs"});
    if (l.has("controllers")) {
      const JsonView c = l.at("controllers");
      c.require_array();
      for (std::size_t i = 0; i < c.size(); ++i) {
        if (!c.raw()[i].is_string()) c.at(i).fail("expected a controller name");
        spec.log_controllers.push_back(c.raw()[i].get<std::string>());
      }
    }
    const long max_logged = l.integer_or("max_runs", 8);
    if (max_logged < 0)
      l.fail_field("max_runs", "expected an integer >= 0, got " + std::to_string(max_logged));
    spec.log_max_runs = static_cast<std::size_t>(max_logged);
  }
  if (root.has("claims")) spec.claims = root.choice("claims", {"paper"});

  if (root.has("axes")) {
    const JsonView axes = root.at("axes");
    axes.require_array();
    for (std::size_t i = 0; i < axes.size(); ++i) {
      const JsonView a = axes.at(i);
      a.require_object();
      Axis axis;
      std::vector<JsonView> members;
      if (a.has("zip")) {
        a.only_keys({"zip"});
        const JsonView z = a.at("zip");
        z.require_array();
        if (z.size() == 0) z.fail("empty zip: expected at least one axis");
        for (std::size_t k = 0; k < z.size(); ++k) members.push_back(z.at(k));
      } else {
        members.push_back(a);
      }
      for (const JsonView& mbr : members) {
        mbr.require_object();
        mbr.only_keys({"path", "values", "linspace", "logspace", "workspace_samples"});
        const std::string ap = mbr.string("path");
        if (ap.empty())
          mbr.fail_field("path", "expected a parameter path such as \"trajectory.radius_m\"");
        axis.paths.push_back(ap);
        axis.values.push_back(axis_values(mbr, spec, base.raw()));
        if (axis.values.back().size() != axis.values.front().size())
          mbr.fail("zipped axes must have equal lengths, got " +
                   std::to_string(axis.values.back().size()) + " and " +
                   std::to_string(axis.values.front().size()));
      }
      spec.axes.push_back(std::move(axis));
    }
  }

  // Expand the grid, last axis fastest.
  // Checked product: axis sizes whose product overflows must not wrap to a small count.
  std::size_t total = 1;
  for (std::size_t i = 0; i < spec.axes.size(); ++i) {
    const std::size_t s = spec.axes[i].size();
    if (s != 0 && total > max_runs / s) {
      const std::string lim = max_runs == kMaxStudyRuns
                                  ? " (the limit is 10000000 runs; cdpr study --force lifts it)"
                                  : "";
      root.at("axes").fail("the grid of axes 0.." + std::to_string(i) + " has more than " +
                           std::to_string(max_runs) + " runs (axis " + std::to_string(i) + " has " +
                           std::to_string(s) + " values)" + lim);
    }
    total *= s;
  }
  spec.runs.reserve(total);
  std::vector<std::size_t> idx(spec.axes.size(), 0);
  for (std::size_t r = 0; r < total; ++r) {
    Run run;
    run.id = r;
    run.scenario = base.raw();
    for (std::size_t a = 0; a < spec.axes.size(); ++a)
      for (std::size_t k = 0; k < spec.axes[a].paths.size(); ++k) {
        const auto& v = spec.axes[a].values[k][idx[a]];
        set_path(run.scenario, spec.axes[a].paths[k], v);
        run.params.emplace_back(spec.axes[a].paths[k], v);
      }
    run.hash = hash_text(run.scenario.dump());
    spec.runs.push_back(std::move(run));
    for (std::size_t a = spec.axes.size(); a-- > 0;) {
      if (++idx[a] < spec.axes[a].size()) break;
      idx[a] = 0;
    }
  }
  // Check every scenario before anything runs, in parallel (about 1 ms a run: a 10^6-run
  // sweep checks in 30 s on 32 threads), reporting the first bad run in run order.
  if (validate) {
    const long n = static_cast<long>(spec.runs.size());
    std::vector<std::string> errors(spec.runs.size());
    std::vector<char> config_error(spec.runs.size(), 0);
    InputLog inputs;  // every file the scenarios read, each thread's log merged into it
#pragma omp parallel
    {
      InputLog mine;
#pragma omp for schedule(dynamic, 16)
      for (long r = 0; r < n; ++r) {
        const Run& run = spec.runs[static_cast<std::size_t>(r)];
        try {
          const Scenario sc =
              scenario_from_json(run.scenario, path + " (base + axes)", spec.base_dir);
          // A run that starts at rest at home needs a robot that can hold the platform there.
          require_feasible_home(sc, run.scenario, spec.base_dir, path);
        } catch (const ConfigError& e) {
          std::string ps;
          for (const auto& [k, v] : run.params)
            ps += (ps.empty() ? "" : ", ") + k + " = " + v.dump();
          errors[static_cast<std::size_t>(r)] =
              std::string(e.what()) +
              (ps.empty() ? std::string() : " [in run " + std::to_string(r) + ": " + ps + "]");
          config_error[static_cast<std::size_t>(r)] = 1;
        } catch (const std::exception& e) {
          errors[static_cast<std::size_t>(r)] = e.what();
        }
      }
#pragma omp critical(cdpr_spec_inputs)
      inputs.merge(mine);
    }
    for (const auto& [resolved, f] : inputs.files()) spec.inputs.push_back(f);
    for (std::size_t r = 0; r < errors.size(); ++r)
      if (!errors[r].empty()) {
        if (config_error[r]) throw ConfigError(errors[r]);
        throw std::runtime_error(errors[r]);
      }
  }
  return spec;
}

namespace detail {

std::set<std::size_t> logged_runs(const Spec& spec) {
  std::set<std::size_t> logged;
  for (const Run& r : spec.runs) {
    if (logged.size() >= spec.log_max_runs) break;
    std::string type = "integrated";
    if (r.scenario.contains("controller") && r.scenario["controller"].contains("type"))
      type = r.scenario["controller"]["type"].get<std::string>();
    for (const auto& c : spec.log_controllers)
      if (c == type || c == "all") logged.insert(r.id);
  }
  return logged;
}

}  // namespace detail

}  // namespace cdpr::study

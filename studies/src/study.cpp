#include "study.hpp"

#include <ceres/version.h>
#include <fcntl.h>
#include <omp.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "cdpr/build_info.hpp"
#include "cdpr/io/atomic_file.hpp"
#include "cdpr/io/json_view.hpp"
#include "cdpr/io/scenario_json.hpp"
#include "cdpr/io/sim_output.hpp"
#include "cdpr/sim/simulation.hpp"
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
      a.fail_field(log ? "logspace" : "linspace", "expected [start, stop, count] with count >= 1");
    const int c = static_cast<int>(count);
    // An integral linspace (e.g. seeds [1, 1000, 1000]) gives integers, so integer fields
    // such as seeds accept it.
    const bool integral = !log && n[0] == std::floor(n[0]) && n[1] == std::floor(n[1]) &&
                          (c == 1 || std::fmod(n[1] - n[0], c - 1) == 0.0);
    for (int i = 0; i < c; ++i) {
      const double u = c == 1 ? 0.0 : static_cast<double>(i) / (c - 1);
      const double x = n[0] + u * (n[1] - n[0]);
      if (integral)
        out.push_back(static_cast<long>(std::llround(x)));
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

Spec load_spec(const std::string& path, bool validate) {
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
  if (spec.name.empty() || spec.name.find('/') != std::string::npos)
    root.fail_field("name", "expected a non-empty name without '/'");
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
    spec.log_max_runs = static_cast<std::size_t>(l.integer_or("max_runs", 8));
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
  std::size_t total = 1;
  for (const Axis& a : spec.axes) total *= a.size();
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
#pragma omp parallel for schedule(dynamic, 16)
    for (long r = 0; r < n; ++r) {
      const Run& run = spec.runs[static_cast<std::size_t>(r)];
      try {
        (void)scenario_from_json(run.scenario, path + " (base + axes)", spec.base_dir);
      } catch (const ConfigError& e) {
        std::string ps;
        for (const auto& [k, v] : run.params) ps += (ps.empty() ? "" : ", ") + k + " = " + v.dump();
        errors[static_cast<std::size_t>(r)] =
            std::string(e.what()) +
            (ps.empty() ? std::string() : " [in run " + std::to_string(r) + ": " + ps + "]");
        config_error[static_cast<std::size_t>(r)] = 1;
      } catch (const std::exception& e) {
        errors[static_cast<std::size_t>(r)] = e.what();
      }
    }
    for (std::size_t r = 0; r < errors.size(); ++r)
      if (!errors[r].empty()) {
        if (config_error[r]) throw ConfigError(errors[r]);
        throw std::runtime_error(errors[r]);
      }
  }
  return spec;
}

namespace detail {

std::map<std::size_t, nlohmann::json> read_journal(const std::string& path,
                                                   const std::string& spec_hash,
                                                   std::size_t* good_bytes, bool* has_header,
                                                   std::vector<std::size_t>* duplicates) {
  std::map<std::size_t, nlohmann::json> records;
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t good_end = 0, pos = 0;
  bool header_ok = false;
  while (true) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) break;  // an unterminated last line was cut mid-write
    nlohmann::json j = nlohmann::json::parse(text.substr(pos, nl - pos), nullptr, false);
    if (j.is_discarded()) break;
    if (pos == 0) {
      if (!j.contains("spec_hash") || j["spec_hash"] != spec_hash)
        throw std::runtime_error(path +
                                 ": this journal belongs to another version of the spec "
                                 "(hash " +
                                 j.value("spec_hash", std::string("?")) + ", now " + spec_hash +
                                 "); rerun with --fresh to start over");
      header_ok = true;
    } else {
      const std::size_t id = j.at("run_id").get<std::size_t>();
      if (records.count(id) && duplicates) duplicates->push_back(id);
      records[id] = j;
    }
    good_end = nl + 1;
    pos = nl + 1;
  }
  if (good_bytes) *good_bytes = good_end;
  if (has_header) *has_header = header_ok;
  return records;
}

Journal::Journal(const std::string& path, const std::string& spec_hash, bool fresh) : path_(path) {
  if (fresh) std::remove(path.c_str());
  std::size_t good_end = 0;
  bool header_ok = false;
  records_ = read_journal(path, spec_hash, &good_end, &header_ok);
  if (fs::exists(path) && good_end < fs::file_size(path))
    fs::resize_file(path, good_end);  // drop a torn last line
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd_ < 0) throw std::runtime_error(path + ": cannot open the journal for writing");
  if (!header_ok) append(nlohmann::json{{"spec_hash", spec_hash}});
}

void Journal::sync() {
  if (::fsync(fd_) != 0) throw std::runtime_error(path_ + ": fsync failed");
}

Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);
}

void Journal::append(const nlohmann::json& record, bool sync_now) {
  const std::string line = record.dump() + "\n";
  std::size_t off = 0;
  while (off < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + off, line.size() - off);
    if (n <= 0) throw std::runtime_error(path_ + ": write failed");
    off += static_cast<std::size_t>(n);
  }
  if (sync_now) sync();
  if (record.contains("run_id")) records_[record["run_id"].get<std::size_t>()] = record;
}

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

nlohmann::json execute_run(const Spec& spec, const Run& run, bool log, const std::string& out) {
  nlohmann::json rec;
  rec["run_id"] = run.id;
  rec["hash"] = run.hash;
  try {
    Scenario sc = scenario_from_json(run.scenario, spec.file, spec.base_dir);
    if (!log) sc.sim.log_rate_hz = 0;
    const SimResult res = simulate(sc);
    rec["metrics"] = metrics_to_json(res);
    rec["status"] = to_string(res.status);
    if (log)
      write_log_csv(res, sc.plant_robot->num_cables(),
                    out + "/logs/run_" + std::to_string(run.id) + ".csv");
  } catch (const std::exception& e) {
    rec["status"] = "failed";
    rec["error"] = e.what();
  }
  return rec;
}

}  // namespace detail

namespace {

using detail::Journal;

std::atomic<bool> g_interrupted{false};
extern "C" void on_sigint(int) { g_interrupted = true; }

nlohmann::json provenance(const Spec& spec) {
  nlohmann::json manifest;
  manifest["study"] = spec.name;
  manifest["spec_file"] = spec.file;
  manifest["spec_hash"] = spec.hash;
  manifest["spec"] = spec.raw;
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

void progress_bar(std::size_t done, std::size_t total, double elapsed_s, std::size_t done_here) {
  const int width = 30;
  const int fill = total ? static_cast<int>(width * done / total) : width;
  const double eta =
      done_here ? elapsed_s / static_cast<double>(done_here) * static_cast<double>(total - done)
                : 0.0;
  std::fprintf(stderr, "\r[%.*s%.*s] %zu/%zu runs, %.0f s elapsed, ETA %.0f s   ", fill,
               "##############################", width - fill, "..............................",
               done, total, elapsed_s, eta);
}

bool in_shard(std::size_t id, long k, long n) {
  return n <= 0 || static_cast<long>(id % static_cast<std::size_t>(n)) == k - 1;
}

}  // namespace

std::string shard_dir(const std::string& out_dir, long k, long n) {
  return out_dir + "/shard-" + std::to_string(k) + "-of-" + std::to_string(n);
}

int run_study(const Spec& spec, const RunnerOptions& opt) {
  const MpiInfo& mpi = mpi_info();
  const bool sharded = opt.shard_count > 0;
  if (sharded && (opt.shard_index < 1 || opt.shard_index > opt.shard_count))
    throw std::runtime_error("--shard: expected K/N with 1 <= K <= N, got " +
                             std::to_string(opt.shard_index) + "/" +
                             std::to_string(opt.shard_count));
  const std::string base_out =
      opt.out_dir.empty() ? std::string("results/") + spec.name : opt.out_dir;
  const std::string out =
      sharded ? shard_dir(base_out, opt.shard_index, opt.shard_count) : base_out;
  const int threads = opt.threads > 0 ? opt.threads : omp_get_max_threads();
  const std::set<std::size_t> logged = detail::logged_runs(spec);

  if (mpi.rank > 0) {  // an MPI worker: rank 0 owns the journal and the outputs
    if (!logged.empty()) fs::create_directories(out + "/logs");
    detail::mpi_worker(spec, logged, out, threads);
    return 0;
  }

  fs::create_directories(out);
  const auto wall0 = std::chrono::steady_clock::now();
  std::vector<std::size_t> slice;  // the run ids this invocation is responsible for
  for (const Run& r : spec.runs)
    if (in_shard(r.id, opt.shard_index, opt.shard_count)) slice.push_back(r.id);
  nlohmann::json shard_manifest;
  if (sharded) {
    const std::string sm = out + "/shard.json";
    if (fs::exists(sm) && !opt.fresh) {
      const nlohmann::json old = read_json_file(sm);
      if (old.value("shard_index", 0L) != opt.shard_index ||
          old.value("shard_count", 0L) != opt.shard_count)
        throw std::runtime_error(sm + ": this folder holds another shard (" +
                                 std::to_string(old.value("shard_index", 0L)) + "/" +
                                 std::to_string(old.value("shard_count", 0L)) +
                                 "); rerun with --fresh to start over");
    }
    shard_manifest = provenance(spec);
    shard_manifest["shard_index"] = opt.shard_index;
    shard_manifest["shard_count"] = opt.shard_count;
    shard_manifest["shard_rule"] = "run_id % shard_count == shard_index - 1";
    shard_manifest["run_ids"] = slice;
    shard_manifest["runs_total"] = slice.size();
    shard_manifest["runs_done"] = 0;
    shard_manifest["complete"] = false;
  }
  Journal journal(out + "/journal.jsonl", spec.hash, opt.fresh);
  if (sharded) write_file_atomic(out + "/shard.json", shard_manifest.dump(2) + "\n");

  std::vector<std::size_t> pending;
  for (std::size_t id : slice) {
    const Run& r = spec.runs[id];
    auto it = journal.records().find(r.id);
    if (it == journal.records().end()) {
      pending.push_back(r.id);
    } else if (it->second.value("hash", std::string()) != r.hash) {
      throw std::runtime_error(out + "/journal.jsonl: run " + std::to_string(r.id) +
                               " was made from a different scenario; rerun with --fresh");
    }
  }
  const std::size_t already = slice.size() - pending.size();
  if (opt.progress && already > 0)
    std::fprintf(stderr, "study %s: resuming, %zu of %zu runs already done\n", spec.name.c_str(),
                 already, slice.size());
  if (!logged.empty()) fs::create_directories(out + "/logs");

  const auto report = [&](std::size_t done_here) {
    if (opt.progress)
      progress_bar(already + done_here, slice.size(),
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(),
                   done_here);
  };
  g_interrupted = false;
  auto old_handler = std::signal(SIGINT, on_sigint);
  std::size_t done_here = 0;
  int threads_total = threads;
  std::string first_error;
  report(0);

  if (mpi.size > 1) {
    done_here =
        detail::mpi_master(spec, pending, logged, out, threads, journal, report, &threads_total);
  } else {
    const long n_pending = static_cast<long>(pending.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (long k = 0; k < n_pending; ++k) {
      if (g_interrupted) continue;
      const Run& run = spec.runs[pending[static_cast<std::size_t>(k)]];
      const nlohmann::json rec = detail::execute_run(spec, run, logged.count(run.id) > 0, out);
      if (g_interrupted && rec["status"] == "failed") continue;
#pragma omp critical(journal)
      {
        try {
          journal.append(rec);
        } catch (const std::exception& e) {
          if (first_error.empty()) first_error = e.what();
          g_interrupted = true;
        }
        ++done_here;
        report(done_here);
      }
    }
  }
  std::signal(SIGINT, old_handler);
  if (opt.progress) std::fprintf(stderr, "\n");
  if (!first_error.empty()) throw std::runtime_error(first_error);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  std::size_t done_in_slice = 0;
  for (std::size_t id : slice) done_in_slice += journal.records().count(id);
  const bool complete = done_in_slice == slice.size();
  nlohmann::json manifest = sharded ? shard_manifest : provenance(spec);
  if (!sharded) write_tables(spec, journal.records(), out);
  manifest["threads"] = threads;
  manifest["mpi_ranks"] = mpi.size;
  manifest["threads_total"] = threads_total;
  manifest["runs_total"] = slice.size();
  manifest["runs_done"] = done_in_slice;
  manifest["runs_this_invocation"] = done_here;
  manifest["runs_resumed"] = already;
  manifest["wall_s_this_invocation"] = wall;
  manifest["complete"] = complete;
  write_file_atomic(out + (sharded ? "/shard.json" : "/manifest.json"), manifest.dump(2) + "\n");
  if (opt.progress)
    std::fprintf(stderr, "study %s: %zu/%zu runs in %s (%.2f s this time, %d threads%s)\n",
                 spec.name.c_str(), done_in_slice, slice.size(), out.c_str(), wall, threads_total,
                 mpi.size > 1 ? (", " + std::to_string(mpi.size) + " MPI ranks").c_str() : "");
  return g_interrupted ? 130 : 0;
}

int merge_shards(const Spec& spec, const std::vector<std::string>& dirs_in,
                 const std::string& out_dir) {
  const std::string out = out_dir.empty() ? std::string("results/") + spec.name : out_dir;
  std::vector<std::string> dirs = dirs_in;
  if (dirs.empty()) {
    if (fs::is_directory(out))
      for (const auto& e : fs::directory_iterator(out)) {
        const std::string n = e.path().filename().string();
        if (e.is_directory() && n.rfind("shard-", 0) == 0 && n.find("-of-") != std::string::npos)
          dirs.push_back(e.path().string());
      }
    std::sort(dirs.begin(), dirs.end());
    if (dirs.empty())
      throw std::runtime_error("study merge: no shard folders given and none found in " + out +
                               " (expected shard-K-of-N folders)");
  }
  const std::string hint = " (merge " + spec.file + ")";
  long n = 0;
  std::string n_from;
  std::map<long, std::string> by_index;      // K -> folder
  std::map<std::size_t, std::string> owner;  // run id -> folder
  std::map<std::size_t, nlohmann::json> records;
  std::vector<nlohmann::json> shard_manifests;
  for (const std::string& d : dirs) {
    const std::string sm = d + "/shard.json";
    if (!fs::is_directory(d)) throw std::runtime_error(d + ": no such shard folder" + hint);
    if (!fs::exists(sm))
      throw std::runtime_error(d + ": not a shard folder (no shard.json; run `cdpr study " +
                               spec.file + " --shard K/N` to make one)");
    const nlohmann::json m = read_json_file(sm);
    const std::string h = m.value("spec_hash", std::string("?"));
    if (h != spec.hash)
      throw std::runtime_error(d + ": shard of another spec (spec hash " + h + ", " + spec.file +
                               " has " + spec.hash +
                               "); shards from different specs cannot be "
                               "merged");
    const long k = m.value("shard_index", 0L), nk = m.value("shard_count", 0L);
    if (nk < 1 || k < 1 || k > nk) throw std::runtime_error(sm + ": bad shard_index/shard_count");
    if (n == 0) {
      n = nk;
      n_from = d;
    } else if (nk != n) {
      throw std::runtime_error(d + ": shard " + std::to_string(k) + "/" + std::to_string(nk) +
                               " does not match " + n_from + " (shard count " + std::to_string(n) +
                               "); shards of different splits cannot be "
                               "merged");
    }
    if (by_index.count(k))
      throw std::runtime_error(d + ": duplicate shard " + std::to_string(k) + "/" +
                               std::to_string(n) + ", also in " + by_index[k]);
    by_index[k] = d;
    std::vector<std::size_t> dup;
    const auto recs = detail::read_journal(d + "/journal.jsonl", spec.hash, nullptr, nullptr, &dup);
    if (!dup.empty())
      throw std::runtime_error(d + "/journal.jsonl: duplicate run " + std::to_string(dup[0]) +
                               " (the journal holds it twice)");
    for (const auto& [id, rec] : recs) {
      if (id >= spec.runs.size())
        throw std::runtime_error(d + "/journal.jsonl: run " + std::to_string(id) +
                                 " does not exist in " + spec.file);
      if (owner.count(id))
        throw std::runtime_error(d + ": duplicate run " + std::to_string(id) + ", also in " +
                                 owner[id]);
      if (!in_shard(id, k, n))
        throw std::runtime_error(d + ": run " + std::to_string(id) + " does not belong to shard " +
                                 std::to_string(k) + "/" + std::to_string(n));
      if (rec.value("hash", std::string()) != spec.runs[id].hash)
        throw std::runtime_error(d + "/journal.jsonl: run " + std::to_string(id) +
                                 " was made from a different scenario");
      owner[id] = d;
      records[id] = rec;
    }
    std::vector<std::size_t> missing;
    for (const Run& r : spec.runs)
      if (in_shard(r.id, k, n) && !recs.count(r.id)) missing.push_back(r.id);
    if (!missing.empty()) {
      std::string list;
      for (std::size_t i = 0; i < missing.size() && i < 10; ++i)
        list += (i ? ", " : "") + std::to_string(missing[i]);
      if (missing.size() > 10) list += ", ...";
      throw std::runtime_error(d + ": shard " + std::to_string(k) + "/" + std::to_string(n) +
                               " is incomplete: " + std::to_string(missing.size()) +
                               " run(s) missing (" + list + "); finish it with `cdpr study " +
                               spec.file + " --shard " + std::to_string(k) + "/" +
                               std::to_string(n) + "`");
    }
    shard_manifests.push_back(m);
  }
  std::string absent;
  for (long k = 1; k <= n; ++k)
    if (!by_index.count(k)) absent += (absent.empty() ? "" : ", ") + std::to_string(k);
  if (!absent.empty())
    throw std::runtime_error("study merge: missing shard(s) " + absent + " of " +
                             std::to_string(n) + " (got " + std::to_string(by_index.size()) +
                             " folder(s): " +
                             [&] {
                               std::string s;
                               for (const auto& [k, d] : by_index) s += (s.empty() ? "" : ", ") + d;
                               return s;
                             }() +
                             ")");
  if (records.size() != spec.runs.size())
    throw std::runtime_error("study merge: " + std::to_string(records.size()) + " of " +
                             std::to_string(spec.runs.size()) + " runs found");

  // The merged journal (so `cdpr study SPEC --out OUT` sees a finished study), the tables and
  // the logs, as a single process would have written them.
  fs::create_directories(out);
  std::string journal = nlohmann::json{{"spec_hash", spec.hash}}.dump() + "\n";
  for (const auto& [id, rec] : records) journal += rec.dump() + "\n";
  write_file_atomic(out + "/journal.jsonl", journal);
  for (const auto& [k, d] : by_index)
    if (fs::is_directory(d + "/logs")) {
      fs::create_directories(out + "/logs");
      for (const auto& e : fs::directory_iterator(d + "/logs"))
        fs::copy_file(e.path(), out + "/logs/" + e.path().filename().string(),
                      fs::copy_options::overwrite_existing);
    }
  write_tables(spec, records, out);
  nlohmann::json manifest = provenance(spec);
  manifest["merged_from"] = nlohmann::json::array();
  double wall = 0;
  for (const auto& m : shard_manifests) {
    manifest["merged_from"].push_back(
        {{"shard", std::to_string(m.value("shard_index", 0L)) + "/" + std::to_string(n)},
         {"git_commit", m.value("git_commit", std::string())},
         {"wall_s", m.value("wall_s_this_invocation", 0.0)}});
    wall += m.value("wall_s_this_invocation", 0.0);
  }
  manifest["runs_total"] = spec.runs.size();
  manifest["runs_done"] = records.size();
  manifest["shard_count"] = n;
  manifest["wall_s_shards_sum"] = wall;
  manifest["complete"] = true;
  write_file_atomic(out + "/manifest.json", manifest.dump(2) + "\n");
  return 0;
}

}  // namespace cdpr::study

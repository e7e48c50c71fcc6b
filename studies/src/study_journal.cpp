// The journal of a study: one fsync'd JSON line per finished run, the resume record.
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <stdexcept>
#include <string>

#include "cdpr/io/atomic_file.hpp"
#include "study_internal.hpp"

namespace cdpr::study::detail {

namespace fs = std::filesystem;

namespace {

// A journal split into its lines, each checked. Only complete lines ('\n'-terminated) count: an
// unterminated last line is a write cut by a crash (`torn`), normal and dropped silently.
struct Scan {
  bool header_ok = false;
  std::string header_hash;                               // of a parseable header line, else empty
  std::vector<std::pair<std::size_t, std::string>> bad;  // (1-based line, why)
  std::vector<std::string> kept;                         // good record lines, in order
  std::size_t lines = 0, good_end = 0;
  bool torn = false;
};

// The record schema (what execute_run writes, cdpr/io/sim_output.hpp's metrics_to_json). Each
// check returns "field: expected ..., got ..." or empty; numbers may be null (JSON has no inf).
std::string got(const nlohmann::json& v) {
  std::string t = v.dump();
  if (t.size() > 40) t = t.substr(0, 37) + "...";
  return t;
}
std::string expect_number(const nlohmann::json& obj, const std::string& key,
                          const std::string& where, bool required) {
  if (!obj.contains(key)) return required ? where + key + ": missing (expected a number)" : "";
  const nlohmann::json& v = obj[key];
  if (v.is_number() || v.is_null()) return std::string();
  return where + key + ": expected a number, got " + got(v);
}
std::string expect_numbers(const nlohmann::json& obj, const std::string& key,
                           const std::string& where, bool required) {
  if (!obj.contains(key)) return required ? where + key + ": missing (expected an object)" : "";
  const nlohmann::json& v = obj[key];
  if (!v.is_object()) return where + key + ": expected an object of numbers, got " + got(v);
  for (const auto& [k, x] : v.items())
    if (!x.is_number() && !x.is_null())
      return where + key + "." + k + ": expected a number, got " + got(x);
  return std::string();
}
std::string stability_problem(const nlohmann::json& m) {
  if (!m.contains("stability")) return "metrics.stability: missing (expected an object)";
  const nlohmann::json& st = m["stability"];
  if (!st.is_object()) return "metrics.stability: expected an object, got " + got(st);
  const nlohmann::json c = st.value("class", nlohmann::json());
  if (!c.is_string() || (c != "stable" && c != "limit_cycle" && c != "diverged"))
    return "metrics.stability.class: expected \"stable\", \"limit_cycle\" or \"diverged\", got " +
           got(c);
  if (st.contains("reason") && !st["reason"].is_string())
    return "metrics.stability.reason: expected a string, got " + got(st["reason"]);
  for (const auto& [k, x] : st.items())
    if (k != "class" && k != "reason" && !x.is_number() && !x.is_null())
      return "metrics.stability." + k + ": expected a number, got " + got(x);
  return std::string();
}
std::string metrics_problem(const nlohmann::json& j) {
  if (!j.contains("metrics")) return "metrics: missing (a finished run has its metrics)";
  const nlohmann::json& m = j["metrics"];
  if (!m.is_object()) return "metrics: expected an object, got " + got(m);
  for (const char* g : {"rms", "max"})
    if (std::string w = expect_numbers(m, g, "metrics.", true); !w.empty()) return w;
  for (const char* g : {"interference", "estimator"})
    if (std::string w = expect_numbers(m, g, "metrics.", false); !w.empty()) return w;
  for (const char* k : {"min_tension_N", "max_tension_N", "time_below_min_s",
                        "max_internal_force_N", "rms_internal_force_N", "simulated_s",
                        "plant_step_s", "gain_scale", "spectral_radius", "t_diverged_s", "steps",
                        "td_infeasible_steps", "td_first_infeasible_s", "substeps_per_sample"})
    if (std::string w = expect_number(m, k, "metrics.", false); !w.empty()) return w;
  return stability_problem(m);
}

// Why a record line is not a record of this spec's `n_runs` runs, or empty when it is one.
std::string record_problem(const nlohmann::json& j, std::size_t n_runs) {
  if (j.is_discarded()) return "not valid JSON";
  if (!j.is_object()) return "not a JSON object";
  if (j.contains("spec_hash") && !j.contains("run_id"))
    return "a second header (two processes wrote this journal?)";
  if (!j.contains("run_id")) return "no run_id";
  if (!j["run_id"].is_number_unsigned())
    return "run_id: expected an integer in 0.." + std::to_string(n_runs ? n_runs - 1 : 0) +
           ", got " + got(j["run_id"]);
  const std::size_t id = j["run_id"].get<std::size_t>();
  if (id >= n_runs)
    return "run_id: " + std::to_string(id) + " is not a run of the spec (it has runs 0 to " +
           std::to_string(n_runs) + " - 1)";
  if (!j.contains("hash") || !j["hash"].is_string()) return "no scenario hash";
  const nlohmann::json st = j.value("status", nlohmann::json());
  if (!st.is_string() || (st != "ok" && st != "diverged" && st != "failed"))
    return "status: expected \"ok\", \"diverged\" or \"failed\", got " + got(st);
  if (st == "failed") {
    if (!j.contains("error") || !j["error"].is_string())
      return "error: expected the failed run's message (a string)";
    return std::string();
  }
  return metrics_problem(j);
}

// The input files that differ between a journal's header and the spec's (empty: none), e.g.
// "robots/my.json changed (sha256 0c1d2e3f... when the journal began, now 9a8b7c6d...)".
std::string changed_inputs(const nlohmann::json& old_header, const nlohmann::json& now) {
  if (!old_header.contains("inputs") || !old_header["inputs"].is_array())
    return "the journal records no input files (written by an older cdpr)";
  // By resolved path: the same file named from another working directory is the same input.
  std::map<std::string, std::pair<std::string, std::string>> before, after;  // -> (path, sha)
  auto fill = [](const nlohmann::json& list, auto& into) {
    for (const auto& f : list)
      if (f.is_object() && f.value("resolved", nlohmann::json()).is_string())
        into[f["resolved"].get<std::string>()] = {f.value("path", std::string("?")),
                                                  f.value("sha256", std::string("?"))};
  };
  fill(old_header["inputs"], before);
  fill(now["inputs"], after);
  std::string out;
  auto add = [&out](const std::string& what) { out += (out.empty() ? "" : "; ") + what; };
  for (const auto& [resolved, ps] : after) {
    const auto it = before.find(resolved);
    if (it == before.end())
      add(ps.first + " is a new input");
    else if (it->second.second != ps.second)
      add(ps.first + " changed (sha256 " + it->second.second.substr(0, 12) +
          "... when the journal began, now " + ps.second.substr(0, 12) + "...)");
  }
  for (const auto& [resolved, ps] : before)
    if (!after.count(resolved)) add(ps.first + " is no longer an input");
  return out;
}

// Why a first line with a spec hash is not a well-formed header of this spec's `n_runs` runs
// (empty: it is one). Whether its hash and input files are this spec's is checked afterwards.
std::string header_problem(const nlohmann::json& j, std::size_t n_runs) {
  if (j.contains("runs") && j["runs"] != n_runs)
    return "runs: " + got(j["runs"]) + ", but the spec has " + std::to_string(n_runs);
  if (!j.contains("inputs")) return std::string();  // written by an older cdpr: see below
  if (!j["inputs"].is_array()) return "inputs: expected an array, got " + got(j["inputs"]);
  for (std::size_t k = 0; k < j["inputs"].size(); ++k) {
    const nlohmann::json& f = j["inputs"][k];
    if (!f.is_object())
      return "inputs[" + std::to_string(k) + "]: expected an object, got " + got(f);
    for (const char* key : {"path", "resolved", "sha256"})
      if (!f.contains(key) || !f[key].is_string())
        return "inputs[" + std::to_string(k) + "]." + key + ": expected a string, got " +
               (f.contains(key) ? got(f[key]) : std::string("nothing"));
  }
  return std::string();
}

Scan scan(const std::string& path, const nlohmann::json& header) {
  const std::string spec_hash = header["spec_hash"].get<std::string>();
  const std::size_t n_runs = header.value("runs", std::size_t{0});
  std::map<std::size_t, std::size_t> line_of;  // run id -> the line that recorded it first
  std::error_code ec;
  if (fs::exists(path, ec) && !fs::is_regular_file(path, ec))
    throw std::runtime_error(path +
                             ": not a regular file (a folder?); the journal must be a file: "
                             "remove it, or choose another --out");
  Scan s;
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) {
      s.torn = true;
      break;
    }
    ++s.lines;
    const std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (s.lines == 1) {
      if (!j.is_discarded() && j.is_object() && j.contains("spec_hash") &&
          j["spec_hash"].is_string() && !j.contains("run_id")) {
        s.header_hash = j["spec_hash"].get<std::string>();
        if (s.header_hash != spec_hash)
          throw std::runtime_error(path +
                                   ": this journal belongs to another version of the spec "
                                   "(hash " +
                                   s.header_hash + ", now " + spec_hash +
                                   "); rerun with --fresh to start over");
        // A damaged header cannot vouch for the input files its runs read: not repairable.
        if (const std::string why = header_problem(j, n_runs); !why.empty())
          throw std::runtime_error(path + ":1: the journal's header is damaged: " + why +
                                   "; its runs cannot be matched to their input files, so they "
                                   "are not resumed; rerun with --fresh to start over");
        const std::string changed = changed_inputs(j, header);
        if (!changed.empty())
          throw std::runtime_error(path +
                                   ": this journal belongs to other input files: " + changed +
                                   ". Its runs are not resumed; rerun with --fresh to start over");
        s.header_ok = true;
      } else {
        s.bad.emplace_back(1, "not the journal's header");
      }
      s.good_end = pos;
      continue;
    }
    std::string why = record_problem(j, n_runs);
    if (why.empty()) {
      const std::size_t id = j["run_id"].get<std::size_t>();
      const auto [it, first] = line_of.emplace(id, s.lines);
      if (!first)
        why = "run " + std::to_string(id) + " is already recorded on line " +
              std::to_string(it->second) + " (a duplicate)";
    }
    if (why.empty())
      s.kept.push_back(line);
    else
      s.bad.emplace_back(s.lines, why);
    s.good_end = pos;
  }
  return s;
}

}  // namespace

nlohmann::json journal_header(const Spec& spec) {
  nlohmann::json inputs = nlohmann::json::array();
  for (const InputFile& f : spec.inputs)
    inputs.push_back({{"path", f.path}, {"resolved", f.resolved}, {"sha256", f.sha256}});
  return {{"spec_hash", spec.hash}, {"inputs", inputs}, {"runs", spec.runs.size()}};
}

std::map<std::size_t, nlohmann::json> read_journal(const std::string& path,
                                                   const nlohmann::json& header,
                                                   std::size_t* good_bytes, bool* has_header) {
  const Scan s = scan(path, header);
  if (!s.bad.empty()) {
    const auto& [line, why] = s.bad.front();
    std::string more;
    if (s.bad.size() > 1) more = " (and " + std::to_string(s.bad.size() - 1) + " more)";
    throw std::runtime_error(path + ":" + std::to_string(line) + ": corrupt journal line: " + why +
                             more +
                             "; `cdpr study SPEC --out DIR --repair` rewrites the journal "
                             "keeping every valid record, then a rerun redoes the rest");
  }
  std::map<std::size_t, nlohmann::json> records;
  for (const std::string& line : s.kept) {
    nlohmann::json j = nlohmann::json::parse(line);
    const std::size_t id = j["run_id"].get<std::size_t>();
    records[id] = std::move(j);
  }
  if (good_bytes) *good_bytes = s.good_end;
  if (has_header) *has_header = s.header_ok;
  return records;
}

JournalRepair repair_journal(const std::string& path, const nlohmann::json& header) {
  JournalRepair r;
  if (!fs::exists(path)) return r;
  const Scan s = scan(path, header);
  r.kept = s.kept.size();
  r.dropped = s.bad.size() + (s.torn ? 1 : 0);
  for (const auto& b : s.bad) {
    r.dropped_lines.push_back(b.first);
    r.dropped_why.push_back(b.second);
  }
  if (r.dropped == 0) return r;
  // The header is rewritten from the spec: a lost header line is the spec's hash anyway (a
  // header of another spec was refused by scan), and each record's scenario hash is checked
  // against the spec on resume.
  std::string text = header.dump() + "\n";
  for (const std::string& line : s.kept) text += line + "\n";
  write_file_atomic(path, text);
  return r;
}

Journal::Journal(const std::string& path, const nlohmann::json& header, bool fresh) : path_(path) {
  if (fresh) std::remove(path.c_str());
  std::size_t good_end = 0;
  bool header_ok = false;
  records_ = read_journal(path, header, &good_end, &header_ok);
  if (fs::exists(path) && good_end < fs::file_size(path))
    fs::resize_file(path, good_end);  // drop a torn last line
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw WriteError(path + ": cannot open the journal for writing: " + std::strerror(errno));
  size_ = static_cast<std::size_t>(::lseek(fd_, 0, SEEK_END));
  if (!header_ok) append(header);
}

void Journal::sync() {
  if (::fsync(fd_) != 0) {
    broken_ = true;
    throw WriteError(path_ + ": fsync failed: " + std::strerror(errno));
  }
}

Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);
}

void Journal::append(const nlohmann::json& record, bool sync_now) {
  if (broken_) throw WriteError(path_ + ": not written after an earlier write error");
  const std::string line = record.dump() + "\n";
  std::size_t off = 0;
  while (off < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + off, line.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : EIO;
      // Cut the part-written line off, so that no later line follows a torn one; if even that
      // fails, the torn line is the last one and the next start drops it.
      const bool cut = ::ftruncate(fd_, static_cast<off_t>(size_)) == 0;
      (void)cut;
      broken_ = true;
      throw WriteError(path_ + ": write failed: " + std::strerror(err));
    }
    off += static_cast<std::size_t>(n);
  }
  size_ += line.size();
  if (sync_now) sync();
  if (record.contains("run_id")) records_[record["run_id"].get<std::size_t>()] = record;
}

}  // namespace cdpr::study::detail

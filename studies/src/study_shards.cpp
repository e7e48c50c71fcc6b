// Scheduler shards (--shard K/N: the runs with id % N == K - 1) and `cdpr study merge`, which
// combines complete shard folders into the outputs a single process would write.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "cdpr/io/atomic_file.hpp"
#include "cdpr/io/sim_output.hpp"
#include "cdpr/sim/simulation.hpp"
#include "cdpr/studies/study.hpp"
#include "study_internal.hpp"
#include "study_tables.hpp"

namespace cdpr::study {

namespace fs = std::filesystem;

namespace detail {

bool in_shard(std::size_t id, long k, long n) {
  return n <= 0 || static_cast<long>(id % static_cast<std::size_t>(n)) == k - 1;
}

}  // namespace detail

std::string default_out_dir(const std::string& study_name) { return "cdpr-out/" + study_name; }

std::string shard_dir(const std::string& out_dir, long k, long n) {
  return out_dir + "/shard-" + std::to_string(k) + "-of-" + std::to_string(n);
}

int merge_shards(const Spec& spec, const std::vector<std::string>& dirs_in,
                 const std::string& out_dir) {
  const std::string out = out_dir.empty() ? default_out_dir(spec.name) : out_dir;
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
    // A record of a run outside the spec, or twice, is a corrupt line there (read_journal).
    const auto recs = detail::read_journal(d + "/journal.jsonl", detail::journal_header(spec));
    for (const auto& [id, rec] : recs) {
      if (id >= spec.runs.size())
        throw std::runtime_error(d + "/journal.jsonl: run " + std::to_string(id) +
                                 " does not exist in " + spec.file);
      if (owner.count(id))
        throw std::runtime_error(d + ": duplicate run " + std::to_string(id) + ", also in " +
                                 owner[id]);
      if (!detail::in_shard(id, k, n))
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
      if (detail::in_shard(r.id, k, n) && !recs.count(r.id)) missing.push_back(r.id);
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
  // The shard folders are only read (each is locked by its own `cdpr study --shard` while it
  // runs, and a running shard is incomplete, refused above); the merged folder is locked.
  fs::create_directories(out);
  const detail::FolderLock lock(out);
  detail::note_orphans(spec.name, out);
  std::string journal = detail::journal_header(spec).dump() + "\n";
  for (const auto& [id, rec] : records) journal += rec.dump() + "\n";
  write_file_atomic(out + "/journal.jsonl", journal);
  for (const auto& [k, d] : by_index)
    if (fs::is_directory(d + "/logs")) {
      fs::create_directories(out + "/logs");
      for (const auto& e : fs::directory_iterator(d + "/logs")) {
        const std::string name = e.path().filename().string();
        if (!e.is_regular_file() || name.find(".tmp.") != std::string::npos) continue;
        // Through the atomic path, so a copied log is as durable as the journal naming it.
        std::ifstream in(e.path(), std::ios::binary);
        const std::string text((std::istreambuf_iterator<char>(in)),
                               std::istreambuf_iterator<char>());
        if (!in.good() && !in.eof())
          throw std::runtime_error(e.path().string() + ": cannot read the log");
        write_file_atomic(out + "/logs/" + name, text);
      }
    }
  write_tables(spec, records, out);
  detail::write_inputs(spec, out);
  nlohmann::json manifest = detail::provenance(spec);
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

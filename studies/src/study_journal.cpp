// The journal of a study: one fsync'd JSON line per finished run, the resume record.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include "study_internal.hpp"

namespace cdpr::study::detail {

namespace fs = std::filesystem;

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
      const bool has_hash = j.is_object() && j.contains("spec_hash");
      if (!has_hash || j["spec_hash"] != spec_hash)
        throw std::runtime_error(path +
                                 ": line 1: this journal belongs to another version of the spec "
                                 "(hash " +
                                 (has_hash ? j["spec_hash"].dump() : std::string("?")) + ", now " +
                                 spec_hash + "); rerun with --fresh to start over");
      header_ok = true;
    } else {
      const nlohmann::json* rid = j.is_object() && j.contains("run_id") ? &j["run_id"] : nullptr;
      if (!rid || !rid->is_number_unsigned())
        throw std::runtime_error(
            path + ": line " +
            std::to_string(
                std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(pos), '\n') +
                1) +
            ": expected a record with an integer \"run_id\" >= 0, got " +
            (rid ? rid->dump() : std::string("no run_id")) + "; rerun with --fresh to start over");
      const std::size_t id = rid->get<std::size_t>();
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

}  // namespace cdpr::study::detail

// A study folder's guard: one process at a time (flock on DIR/.lock), and the temporary files
// a killed process left behind removed before anything else is written.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <thread>

#include "study_internal.hpp"

namespace cdpr::study::detail {

namespace fs = std::filesystem;

namespace {

std::string read_fd(int fd) {
  std::string s;
  char buf[256];
  ssize_t n;
  off_t off = 0;
  while ((n = ::pread(fd, buf, sizeof buf, off)) > 0) {
    s.append(buf, static_cast<std::size_t>(n));
    off += n;
  }
  while (!s.empty() && (s.back() == '\n' || s.back() == '\0')) s.pop_back();
  return s;
}

// "<digits>" after the last ".tmp." of a file name, as a pid; 0 when the name is not a temporary.
pid_t temporary_pid(const std::string& name) {
  const auto at = name.rfind(".tmp.");
  if (at == std::string::npos || at == 0) return 0;
  const std::string digits = name.substr(at + 5);
  if (digits.empty() || digits.size() > 9 ||
      digits.find_first_not_of("0123456789") != std::string::npos)
    return 0;
  return static_cast<pid_t>(std::stol(digits));
}

bool alive(pid_t pid) { return ::kill(pid, 0) == 0 || errno == EPERM; }

}  // namespace

FolderLock::FolderLock(const std::string& dir) {
  const std::string path = dir + "/.lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw std::runtime_error(path +
                             ": cannot open the folder's lock file: " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    if (err == ENOLCK || err == EOPNOTSUPP) {
      // A filesystem without locks (some network mounts): run, but say that nothing guards it.
      std::fprintf(stderr,
                   "cdpr: warning: %s: the filesystem cannot lock the study folder (%s); do not "
                   "start two studies on it at once\n",
                   dir.c_str(), std::strerror(err));
    } else {
      std::string holder;
      // The holder writes its name just after taking the lock: give it a moment.
      for (int k = 0; k < 50 && holder.empty(); ++k) {
        holder = read_fd(fd_);
        if (holder.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      ::close(fd_);
      fd_ = -1;
      if (err != EWOULDBLOCK)
        throw std::runtime_error(path + ": cannot lock the study folder: " + std::strerror(err));
      throw std::runtime_error(dir + ": the study folder is in use by another process (" +
                               (holder.empty() ? std::string("holder unknown") : holder) +
                               "; lock file " + path +
                               "); wait for it to finish, or give another --out");
    }
  }
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) std::strcpy(host, "?");
  const std::string me =
      "pid " + std::to_string(::getpid()) + " on host " + std::string(host) + "\n";
  // The name is advice for the message above; the lock itself is the flock.
  const bool named = ::ftruncate(fd_, 0) == 0 &&
                     ::pwrite(fd_, me.data(), me.size(), 0) == static_cast<ssize_t>(me.size());
  (void)named;
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock; the file stays (unlinking it would race)
}

std::vector<std::string> remove_orphan_temporaries(const std::string& dir) {
  std::vector<std::string> removed;
  for (const fs::path& d : {fs::path(dir), fs::path(dir) / "logs"}) {
    std::error_code ec;
    if (!fs::is_directory(d, ec)) continue;
    for (const auto& e : fs::directory_iterator(d, ec)) {
      if (!e.is_regular_file(ec)) continue;
      const pid_t pid = temporary_pid(e.path().filename().string());
      if (pid <= 0 || alive(pid)) continue;
      if (fs::remove(e.path(), ec)) removed.push_back(fs::relative(e.path(), dir, ec).string());
    }
  }
  return removed;
}

}  // namespace cdpr::study::detail

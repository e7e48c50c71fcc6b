#include "cdpr/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace cdpr {

namespace {

[[noreturn]] void fail(const std::string& path, const char* what, int err,
                       const std::string& tmp = std::string()) {
  if (!tmp.empty()) std::remove(tmp.c_str());
  throw WriteError(path + ": " + what + ": " + std::strerror(err));
}

}  // namespace

void write_file_atomic(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) fail(path, "cannot make the folder", ec.value());
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail(path, "cannot open a temporary file for writing", errno);
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : EIO;
      ::close(fd);
      fail(path, "write failed", err, tmp);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  // Both matter: on NFS and with delayed allocation a full disk may only show here.
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    fail(path, "write failed (fsync)", err, tmp);
  }
  if (::close(fd) != 0) fail(path, "write failed (close)", errno, tmp);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail(path, "cannot replace", errno, tmp);
  // The rename is durable once the folder is synced; a folder that cannot be opened for that
  // (some filesystems) is not an error of the write, a failing fsync is.
  const int dfd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    const int rc = ::fsync(dfd);
    const int err = errno;
    ::close(dfd);
    if (rc != 0 && err != EINVAL && err != EROFS) fail(path, "write failed (folder fsync)", err);
  }
}

}  // namespace cdpr

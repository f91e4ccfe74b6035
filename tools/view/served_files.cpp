// SPDX-License-Identifier: MIT
#include "served_files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace poselod {

DirectoryHandle::DirectoryHandle(DirectoryHandle&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}

DirectoryHandle& DirectoryHandle::operator=(DirectoryHandle&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

DirectoryHandle::~DirectoryHandle() {
  if (fd_ >= 0) ::close(fd_);
}

bool DirectoryHandle::open(const std::string& path, std::string* error) {
  const int fd = ::open(path.c_str(), O_PATH | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) {
    *error = path + ": " + (errno == ENOTDIR ? std::string("not a directory") : std::string(std::strerror(errno)));
    return false;
  }
  if (fd_ >= 0) ::close(fd_);
  fd_ = fd;
  return true;
}

int open_beneath(int dir_fd, const std::string& relative) {
  if (dir_fd < 0 || relative.empty()) return -1;
  int at = dir_fd;  // not owned while it is dir_fd
  size_t start = 0;
  for (;;) {
    const size_t slash = relative.find('/', start);
    const std::string part = relative.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (part.empty() || part == "." || part == "..") break;
    const bool last = slash == std::string::npos;
    const int flags = last ? O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_NOCTTY | O_CLOEXEC
                           : O_PATH | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC;
    const int next = ::openat(at, part.c_str(), flags);
    if (at != dir_fd) ::close(at);
    if (next < 0) return -1;
    struct stat st;
    // O_PATH | O_NOFOLLOW opens a symlink itself rather than failing: the type check refuses it.
    if (::fstat(next, &st) != 0 || !(last ? S_ISREG(st.st_mode) : S_ISDIR(st.st_mode))) {
      ::close(next);
      return -1;
    }
    if (last) return next;
    at = next;
    start = slash + 1;
  }
  if (at != dir_fd) ::close(at);
  return -1;
}

}  // namespace poselod

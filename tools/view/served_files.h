// SPDX-License-Identifier: MIT
#pragma once

// Opening the files the viewer's server answers with, with no gap between a check and the open.
//
// A served folder is opened once, when the server is set up (DirectoryHandle); a request then
// opens a file beneath it with openat(), one path component at a time, each opened with
// O_NOFOLLOW and checked on the opened descriptor (a folder for the inner components, a regular
// file for the last). So a symlink anywhere below the folder is refused, also one swapped in
// while the request runs: what is checked is what is read. Opening never blocks (O_NONBLOCK: a
// FIFO or a device is refused, not waited on).
//
// Thread-safety: a DirectoryHandle is read-only after open(); open_beneath() may run on any
// number of threads at once.

#include <string>

namespace poselod {

class DirectoryHandle {
 public:
  DirectoryHandle() = default;
  DirectoryHandle(const DirectoryHandle&) = delete;
  DirectoryHandle& operator=(const DirectoryHandle&) = delete;
  DirectoryHandle(DirectoryHandle&& other) noexcept;
  DirectoryHandle& operator=(DirectoryHandle&& other) noexcept;
  ~DirectoryHandle();

  // Opens the folder PATH (symlinks in PATH itself are followed: the caller named it). False
  // with a message naming PATH when it is missing or not a folder.
  bool open(const std::string& path, std::string* error);
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
};

// Opens RELATIVE ("a/b/c.js": components separated by '/', none empty, "." or "..") beneath
// the folder DIR_FD for reading. The descriptor of a regular file, or -1 when a component is
// missing, is a symlink, is not a folder (inner ones) or not a regular file (the last).
int open_beneath(int dir_fd, const std::string& relative);

}  // namespace poselod

// SPDX-License-Identifier: MIT
#include "files/staged_files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace poselod {

namespace {

// Temporary files of outputs being written or staged, for the signal handler to remove. Fixed
// storage and plain flags: the handler may only use async-signal-safe calls (unlink).
constexpr int kMaxPending = 64;
char g_pending[kMaxPending][PATH_MAX];
volatile sig_atomic_t g_pending_used[kMaxPending];

void remember_temporary(const char* name) {
  if (std::strlen(name) >= PATH_MAX) return;
  for (int i = 0; i < kMaxPending; ++i)
    if (!g_pending_used[i]) {
      std::strcpy(g_pending[i], name);
      g_pending_used[i] = 1;
      return;
    }
}

void forget_temporary(const char* name) {
  for (int i = 0; i < kMaxPending; ++i)
    if (g_pending_used[i] && std::strcmp(g_pending[i], name) == 0) g_pending_used[i] = 0;
}

extern "C" void remove_temporaries_and_reraise(int sig) {
  for (int i = 0; i < kMaxPending; ++i)
    if (g_pending_used[i]) ::unlink(g_pending[i]);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

// The temporary file next to `path` (mkstemp's template), for write_temporary and the probe.
std::vector<char> temporary_template(const std::string& path, std::string* dir) {
  const size_t slash = path.rfind('/');
  *dir = slash == std::string::npos ? std::string(".") : path.substr(0, slash);
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  const std::string tmpl = *dir + "/." + base + ".tmp-XXXXXX";
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  return name;
}

// Writes `bytes` to a new flushed temporary file next to `path`; its name in `out_temp`.
bool write_temporary(const std::string& path, const char* data, size_t size, std::string* out_temp, std::string* error) {
  std::string dir;
  std::vector<char> name = temporary_template(path, &dir);
  const int fd = mkstemp(name.data());
  if (fd < 0) {
    *error = path + ": cannot create a temporary file in '" + dir + "' (" + std::strerror(errno) + ")";
    return false;
  }
  remember_temporary(name.data());
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd, data + done, size - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      *error = path + ": write failed (" + std::strerror(errno) + ")";
      ::close(fd);
      ::unlink(name.data());
      forget_temporary(name.data());
      return false;
    }
    done += size_t(n);
  }
  if (::fsync(fd) != 0 || ::fchmod(fd, 0644) != 0) {
    *error = path + ": cannot flush the output (" + std::strerror(errno) + ")";
    ::close(fd);
    ::unlink(name.data());
    forget_temporary(name.data());
    return false;
  }
  ::close(fd);
  *out_temp = name.data();
  return true;
}

}  // namespace

bool write_file_atomic(const std::string& path, const std::string& bytes, std::string* error) {
  StagedFiles files;
  return files.stage(path, bytes, error) && files.commit(error);
}

bool can_create_next_to(const std::string& path, int* error_number) {
  std::string dir;
  std::vector<char> name = temporary_template(path, &dir);
  const int fd = ::mkstemp(name.data());
  if (fd < 0) {
    *error_number = errno;
    return false;
  }
  remember_temporary(name.data());
  ::close(fd);
  ::unlink(name.data());
  forget_temporary(name.data());
  return true;
}

void remove_temporaries_on_signals() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction action = {};
    action.sa_handler = &remove_temporaries_and_reraise;
    sigemptyset(&action.sa_mask);
    ::sigaction(sig, &action, nullptr);
  }
}

StagedFiles::~StagedFiles() {
  for (const auto& f : staged_) {
    ::unlink(f.first.c_str());
    forget_temporary(f.first.c_str());
  }
}

bool StagedFiles::stage(const std::string& path, const std::string& bytes, std::string* error) {
  return stage(path, bytes.data(), bytes.size(), error);
}

bool StagedFiles::stage(const std::string& path, const void* data, size_t size, std::string* error) {
  std::string temp;
  if (!write_temporary(path, static_cast<const char*>(data), size, &temp, error)) return false;
  staged_.push_back({temp, path});
  return true;
}

bool StagedFiles::commit(std::string* error) {
  while (!staged_.empty()) {
    const auto& f = staged_.front();
    if (std::rename(f.first.c_str(), f.second.c_str()) != 0) {
      *error = f.second + ": cannot rename the temporary file into place (" + std::strerror(errno) + ")";
      return false;  // the rest are removed by the destructor
    }
    forget_temporary(f.first.c_str());
    staged_.erase(staged_.begin());
  }
  return true;
}

}  // namespace poselod

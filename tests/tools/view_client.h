// SPDX-License-Identifier: MIT
#pragma once

// The tests of `poselod view` (test_view_command.cpp, test_view_hostile_clients.cpp): the server
// run as a child process, a viewer page folder made for it, and HTTP requests over loopback
// sockets.

#include <sys/types.h>

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace poselod {
namespace test {

using Clock = std::chrono::steady_clock;

// `poselod ARGS` as a child: stdout on a pipe, stderr in a file. Killed (SIGKILL) when the
// object goes, if it still runs.
class Child {
 public:
  Child(const std::vector<std::string>& args, const std::string& stderr_file);
  ~Child();
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  // Reads stdout up to a newline; false on timeout or end of output.
  bool read_line(std::string* line, int timeout_ms);

  // Waits for the child to end: its exit code, -SIGNAL when a signal ended it, or -1000 when it
  // had not ended by the timeout (it is then killed).
  int wait(int timeout_ms);

  pid_t pid() const { return pid_; }
  const std::string& stdout_text() const { return stdout_; }
  std::string stderr_text() const;

 private:
  bool read_some(Clock::time_point deadline);

  pid_t pid_ = -1;
  int out_ = -1;
  std::string stderr_file_, stdout_;
};

// Receive and send timeouts on a socket.
void set_timeouts(int fd, int ms);

// A socket connected to 127.0.0.1:PORT.
int connect_to(int port, int timeout_ms);

// A socket on [::1] (IPv6 loopback); -1 when this machine has none.
int ipv6_socket();

struct Reply {
  int status = 0;  // 0: no complete response head (timeout, closed early)
  std::map<std::string, std::string> headers;  // names lowercased
  std::string body;
  std::string header(const std::string& name) const {
    const auto it = headers.find(name);
    return it == headers.end() ? std::string() : it->second;
  }
};

// Sends `request` as it is on the connected socket FD and reads the response up to the server's
// close; closes FD.
Reply send_on(int fd, const std::string& request);

// Sends `request` as it is on a new connection to PORT.
Reply send_raw(int port, const std::string& request, int timeout_ms = 5000);

// METHOD TARGET HTTP/1.1 with Host 127.0.0.1.
Reply request(int port, const std::string& target, const std::string& method = "GET", int timeout_ms = 5000);

// SIZE bytes from a fixed seed.
std::string random_bytes(size_t size, unsigned seed);

// Reads the address line of `poselod view ... --port 0`: the port, or 0; `base` gets the path
// the address ends in ("/TOKEN").
int start_server(Child& child, std::string* line, std::string* base);

// A viewer page folder as the real one is laid out, with files beside it that are not the
// page's own (a package.json, another npm package, hidden files), which must not be served.
void make_viewer(const std::string& dir, bool with_three);

// `poselod view FILE` with a viewer page made in DIR/viewer, started and listening.
struct Served {
  std::unique_ptr<Child> child;
  std::string line, base;
  int port = 0;

  // SIGTERM ends the server, by that signal.
  void stop();
};

Served serve_file(const std::string& dir, const std::string& file);

}  // namespace test
}  // namespace poselod

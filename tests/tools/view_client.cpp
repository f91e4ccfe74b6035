// SPDX-License-Identifier: MIT
#include "view_client.h"

#include <catch2/catch.hpp>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <csignal>
#include <cstdlib>
#include <random>

#include "support/test_support.h"

namespace poselod {
namespace test {

Child::Child(const std::vector<std::string>& args, const std::string& stderr_file) : stderr_file_(stderr_file) {
  std::vector<std::string> all = {POSELOD_BIN};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(&a[0]);
  argv.push_back(nullptr);
  int fds[2];
  REQUIRE(::pipe2(fds, O_CLOEXEC) == 0);
  pid_ = ::fork();
  REQUIRE(pid_ >= 0);
  if (pid_ == 0) {
    const int err = ::open(stderr_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fds[1], 1);
    if (err >= 0) ::dup2(err, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  out_ = fds[0];
}

Child::~Child() {
  if (pid_ > 0) {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  if (out_ >= 0) ::close(out_);
}

bool Child::read_line(std::string* line, int timeout_ms) {
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    const size_t nl = stdout_.find('\n');
    if (nl != std::string::npos) {
      *line = stdout_.substr(0, nl);
      stdout_.erase(0, nl + 1);
      return true;
    }
    if (!read_some(deadline)) return false;
  }
}

int Child::wait(int timeout_ms) {
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  while (Clock::now() < deadline) {
    read_some(Clock::now() + std::chrono::milliseconds(10));
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      pid_ = -1;
      while (read_some(Clock::now() + std::chrono::milliseconds(10))) {
      }
      return WIFEXITED(status) ? WEXITSTATUS(status) : WIFSIGNALED(status) ? -WTERMSIG(status) : -999;
    }
  }
  return -1000;
}

std::string Child::stderr_text() const { return test::read_file(stderr_file_); }

bool Child::read_some(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
  pollfd p = {out_, POLLIN, 0};
  if (::poll(&p, 1, int(std::max<long long>(0, left))) <= 0) return false;
  char buf[4096];
  const ssize_t n = ::read(out_, buf, sizeof(buf));
  if (n <= 0) return false;
  stdout_.append(buf, size_t(n));
  return true;
}

void set_timeouts(int fd, int ms) {
  timeval tv = {};
  tv.tv_sec = ms / 1000;
  tv.tv_usec = (ms % 1000) * 1000;
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof(tv));
}

int connect_to(int port, int timeout_ms) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  REQUIRE(fd >= 0);
  set_timeouts(fd, timeout_ms);
  sockaddr_in addr = {};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(uint16_t(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0);
  return fd;
}

int ipv6_socket() {
  const int fd = ::socket(AF_INET6, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  const int one = 1;
  ::setsockopt(fd, IPPROTO_IPV6, IPV6_V6ONLY, &one, sizeof(one));
  sockaddr_in6 addr = {};
  addr.sin6_family = AF_INET6;
  addr.sin6_addr = in6addr_loopback;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

Reply send_on(int fd, const std::string& request) {
  Reply reply;
  size_t sent = 0;
  while (sent < request.size()) {
    const ssize_t n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += size_t(n);
  }
  std::string all;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
    if (n <= 0) break;
    all.append(buf, size_t(n));
  }
  ::close(fd);
  const size_t end = all.find("\r\n\r\n");
  if (end == std::string::npos || all.compare(0, 9, "HTTP/1.1 ") != 0) return reply;
  reply.status = std::atoi(all.c_str() + 9);
  size_t at = all.find("\r\n") + 2;
  while (at < end) {
    const size_t eol = all.find("\r\n", at);
    const std::string line = all.substr(at, eol - at);
    const size_t colon = line.find(':');
    if (colon != std::string::npos) {
      std::string name = line.substr(0, colon);
      for (char& c : name) c = char(std::tolower(static_cast<unsigned char>(c)));
      const size_t value = line.find_first_not_of(' ', colon + 1);
      reply.headers[name] = value == std::string::npos ? std::string() : line.substr(value);
    }
    at = eol + 2;
  }
  reply.body = all.substr(end + 4);
  return reply;
}

Reply send_raw(int port, const std::string& request, int timeout_ms) {
  return send_on(connect_to(port, timeout_ms), request);
}

Reply request(int port, const std::string& target, const std::string& method, int timeout_ms) {
  return send_raw(port, method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n", timeout_ms);
}

std::string random_bytes(size_t size, unsigned seed) {
  std::mt19937 rng(seed);
  std::string out(size, '\0');
  for (char& c : out) c = char(rng() & 0xff);
  return out;
}

int start_server(Child& child, std::string* line, std::string* base) {
  if (!child.read_line(line, 10000)) return 0;
  const std::string prefix = "poselod: viewer at http://127.0.0.1:";
  if (line->compare(0, prefix.size(), prefix) != 0) return 0;
  const size_t slash = line->find('/', prefix.size()), end = line->find("/ ", prefix.size());
  if (slash == std::string::npos || end == std::string::npos || end <= slash) return 0;
  *base = line->substr(slash, end - slash);
  return std::atoi(line->c_str() + prefix.size());
}

void make_viewer(const std::string& dir, bool with_three) {
  ::mkdir(dir.c_str(), 0755);
  test::write_file(dir + "/index.html", "<!doctype html><title>viewer</title><script type=module src=src/app.js></script>\n");
  test::write_file(dir + "/viewer.css", "body { margin: 0; }\n");
  test::write_file(dir + "/package.json", "{\"private\": true}\n");
  ::mkdir((dir + "/src").c_str(), 0755);
  test::write_file(dir + "/src/app.js", "import * as THREE from 'three';\n");
  test::write_file(dir + "/src/.hidden.js", "hidden\n");
  test::write_file(dir + "/.hidden.txt", "hidden\n");
  ::mkdir((dir + "/sub").c_str(), 0755);
  test::write_file(dir + "/sub/x.js", "sub\n");
  if (with_three) {
    for (const char* d : {"/node_modules", "/node_modules/three", "/node_modules/three/build", "/node_modules/other",
                          "/node_modules/fzstd", "/node_modules/fzstd/esm"})
      ::mkdir((dir + d).c_str(), 0755);
    test::write_file(dir + "/node_modules/three/build/three.module.js", "export const REVISION = 'test';\n");
    test::write_file(dir + "/node_modules/fzstd/esm/index.mjs", "export function decompress() {}\n");
    test::write_file(dir + "/node_modules/fzstd/package.json", "{\"name\": \"fzstd\"}\n");
    test::write_file(dir + "/node_modules/three/package.json", "{\"name\": \"three\"}\n");
    test::write_file(dir + "/node_modules/other/index.js", "other\n");
  }
}

void Served::stop() {
  REQUIRE(::kill(child->pid(), SIGTERM) == 0);
  CHECK(child->wait(5000) == -SIGTERM);
}

Served serve_file(const std::string& dir, const std::string& file) {
  make_viewer(dir + "/viewer", true);
  Served s;
  s.child = std::make_unique<Child>(std::vector<std::string>{"view", file, "--viewer-dir", dir + "/viewer", "--port", "0"},
                                    dir + "/stderr.txt");
  s.port = start_server(*s.child, &s.line, &s.base);
  CAPTURE(s.line, s.child->stderr_text());
  REQUIRE(s.port > 0);
  return s;
}

}  // namespace test
}  // namespace poselod

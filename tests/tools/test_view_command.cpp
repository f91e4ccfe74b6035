// SPDX-License-Identifier: MIT
// `poselod view`: the localhost server for the browser viewer, run as a child process and
// spoken to over sockets: the page, config.json, the role files (streamed), path checks, an idle
// connection that must not block others, SIGTERM; and the usage and bad-input exits.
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

#include <cctype>
#include <chrono>
#include <csignal>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/test_support.h"

using namespace poselod;

namespace {

using Clock = std::chrono::steady_clock;

// `poselod ARGS` as a child: stdout on a pipe, stderr in a file. Killed (SIGKILL) when the
// object goes, if it still runs.
class Child {
 public:
  Child(const std::vector<std::string>& args, const std::string& stderr_file) : stderr_file_(stderr_file) {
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
  ~Child() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (out_ >= 0) ::close(out_);
  }

  // Reads stdout up to a newline; false on timeout or end of output.
  bool read_line(std::string* line, int timeout_ms) {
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

  // Waits for the child to end: its exit code, -SIGNAL when a signal ended it, or -1000 when it
  // had not ended by the timeout (it is then killed).
  int wait(int timeout_ms) {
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

  pid_t pid() const { return pid_; }
  const std::string& stdout_text() const { return stdout_; }
  std::string stderr_text() const { return test::read_file(stderr_file_); }

 private:
  bool read_some(Clock::time_point deadline) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    pollfd p = {out_, POLLIN, 0};
    if (::poll(&p, 1, int(std::max<long long>(0, left))) <= 0) return false;
    char buf[4096];
    const ssize_t n = ::read(out_, buf, sizeof(buf));
    if (n <= 0) return false;
    stdout_.append(buf, size_t(n));
    return true;
  }

  pid_t pid_ = -1;
  int out_ = -1;
  std::string stderr_file_, stdout_;
};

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

struct Reply {
  int status = 0;  // 0: no complete response head (timeout, closed early)
  std::map<std::string, std::string> headers;  // names lowercased
  std::string body;
  std::string header(const std::string& name) const {
    const auto it = headers.find(name);
    return it == headers.end() ? std::string() : it->second;
  }
};

// Sends `request` as it is and reads the response up to the server's close.
Reply send_raw(int port, const std::string& request, int timeout_ms = 5000) {
  const int fd = connect_to(port, timeout_ms);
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

Reply request(int port, const std::string& target, const std::string& method = "GET", int timeout_ms = 5000) {
  return send_raw(port, method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n", timeout_ms);
}

std::string random_bytes(size_t size, unsigned seed) {
  std::mt19937 rng(seed);
  std::string out(size, '\0');
  for (char& c : out) c = char(rng() & 0xff);
  return out;
}

// Starts `poselod view ARGS --port 0` and reads its address line; the port, or 0.
int start_server(Child& child, std::string* line) {
  if (!child.read_line(line, 5000)) return 0;
  const std::string prefix = "poselod: viewer at http://127.0.0.1:";
  if (line->compare(0, prefix.size(), prefix) != 0) return 0;
  return std::atoi(line->c_str() + prefix.size());
}

void make_viewer(const std::string& dir, bool with_three) {
  ::mkdir(dir.c_str(), 0755);
  test::write_file(dir + "/index.html", "<!doctype html><title>viewer</title><script type=module src=app.js></script>\n");
  test::write_file(dir + "/app.js", "import * as THREE from './node_modules/three/build/three.module.js';\n");
  test::write_file(dir + "/.hidden.txt", "hidden\n");
  ::mkdir((dir + "/sub").c_str(), 0755);
  if (with_three) {
    for (const char* d : {"/node_modules", "/node_modules/three", "/node_modules/three/build"})
      ::mkdir((dir + d).c_str(), 0755);
    test::write_file(dir + "/node_modules/three/build/three.module.js", "export const REVISION = 'test';\n");
  }
}

}  // namespace

TEST_CASE("view serves the page, config.json and the role files, and refuses paths outside them", "[tools][view]") {
  const std::string dir = test::temp_dir("view_serve");
  const std::string viewer = dir + "/viewer", models = dir + "/models", orig = dir + "/orig";
  make_viewer(viewer, true);
  ::mkdir(models.c_str(), 0755);
  ::mkdir(orig.c_str(), 0755);
  ::mkdir((models + "/subdir").c_str(), 0755);
  const std::string gltf_name = "my model #1.gltf";
  const std::string gltf = "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"uri\":\"sibling.bin\",\"byteLength\":1572864}]}\n";
  const std::string sibling = random_bytes(1572864, 11);  // 1.5 MB: streamed in several blocks
  const std::string orig_bytes = random_bytes(3000, 12);
  test::write_file(models + "/" + gltf_name, gltf);
  test::write_file(models + "/sibling.bin", sibling);
  test::write_file(orig + "/orig.glb", orig_bytes);
  test::write_file(dir + "/secret.txt", "secret\n");
  REQUIRE(::symlink((dir + "/secret.txt").c_str(), (models + "/link.txt").c_str()) == 0);
  REQUIRE(::symlink("sibling.bin", (models + "/inside.bin").c_str()) == 0);

  Child child({"view", models + "/" + gltf_name, "--original", orig + "/orig.glb", "--viewer-dir", viewer, "--port", "0"},
              dir + "/stderr.txt");
  std::string line;
  const int port = start_server(child, &line);
  CAPTURE(line, child.stderr_text());
  REQUIRE(port > 0);
  CHECK(line == "poselod: viewer at http://127.0.0.1:" + std::to_string(port) + "/ (Ctrl-C to stop)");

  SECTION("the page and the viewer's files") {
    const std::string index = test::read_file(viewer + "/index.html");
    for (const char* target : {"/", "/index.html"}) {
      CAPTURE(target);
      const Reply r = request(port, target);
      CHECK(r.status == 200);
      CHECK(r.body == index);
      CHECK(r.header("content-type") == "text/html; charset=utf-8");
      CHECK(r.header("content-length") == std::to_string(index.size()));
      CHECK(r.header("cache-control") == "no-store");
      CHECK(r.header("connection") == "close");
    }
    Reply r = request(port, "/app.js?v=2#top");
    CHECK(r.status == 200);
    CHECK(r.body == test::read_file(viewer + "/app.js"));
    CHECK(r.header("content-type") == "text/javascript");
    r = request(port, "/node_modules/three/build/three.module.js");
    CHECK(r.status == 200);
    CHECK(r.body == "export const REVISION = 'test';\n");
  }

  SECTION("config.json names each role, null for the absent one") {
    const Reply r = request(port, "/config.json");
    REQUIRE(r.status == 200);
    CHECK(r.header("content-type") == "application/json");
    const nlohmann::json config = nlohmann::json::parse(r.body);
    CHECK(config["baked"]["name"] == gltf_name);
    CHECK(config["baked"]["kind"] == "gltf");
    CHECK(config["baked"]["url"] == "/files/baked/my%20model%20%231.gltf");
    CHECK(config["original"]["name"] == "orig.glb");
    CHECK(config["original"]["kind"] == "glb");
    CHECK(config["original"]["url"] == "/files/original/orig.glb");
    CHECK(config.contains("stream"));
    CHECK(config["stream"].is_null());
  }

  SECTION("the role files and their folders, streamed whole; HEAD gives the length only") {
    Reply r = request(port, "/files/baked/my%20model%20%231.gltf");
    CHECK(r.status == 200);
    CHECK(r.body == gltf);
    CHECK(r.header("content-type") == "model/gltf+json");
    r = request(port, "/files/baked/sibling.bin");
    CHECK(r.status == 200);
    CHECK(r.header("content-type") == "application/octet-stream");
    CHECK(r.header("content-length") == std::to_string(sibling.size()));
    CHECK(r.body.size() == sibling.size());
    CHECK(r.body == sibling);
    r = request(port, "/files/baked/inside.bin");  // a symlink that stays inside the folder
    CHECK(r.status == 200);
    CHECK(r.body == sibling);
    r = request(port, "/files/original/orig.glb");
    CHECK(r.status == 200);
    CHECK(r.header("content-type") == "model/gltf-binary");
    CHECK(r.body == orig_bytes);
    r = request(port, "/files/baked/sibling.bin", "HEAD");
    CHECK(r.status == 200);
    CHECK(r.header("content-length") == std::to_string(sibling.size()));
    CHECK(r.body.empty());
  }

  SECTION("other methods, paths out of the roots, hidden and missing files") {
    CHECK(request(port, "/", "POST").status == 405);
    CHECK(request(port, "/index.html", "PUT").status == 405);
    for (const char* target :
         {"/../etc/passwd", "/%2e%2e/x", "/%2E%2E/%2e%2e/etc/passwd", "/files/baked/../secret.txt",
          "/files/baked/%2e%2e/secret.txt", "/files/baked/..%2fsecret.txt", "/files/baked/link.txt", "/files/baked/subdir",
          "/files/baked/subdir/", "/files/baked/", "/.hidden.txt", "/sub", "/sub/", "//index.html", "/a%00b",
          "/files%5Cbaked%5Csibling.bin", "/missing.js", "/files/stream/missing.plod", "/files/original/sibling.bin"}) {
      CAPTURE(target);
      const Reply r = request(port, target);
      CHECK(r.status == 404);
      CHECK(r.body.find("secret") == std::string::npos);
    }
    CHECK(request(port, "/%zz").status == 400);
    CHECK(send_raw(port, "GET / HTTP/1.1\r\nX-Long: " + std::string(17000, 'a') + "\r\n\r\n").status == 431);
    CHECK(send_raw(port, "nonsense\r\n\r\n").status == 400);
    // Only this machine's names in Host (a rebound foreign name is refused); none at all is fine.
    CHECK(send_raw(port, "GET /config.json HTTP/1.1\r\nHost: evil.example:" + std::to_string(port) + "\r\n\r\n").status == 403);
    CHECK(send_raw(port, "GET /config.json HTTP/1.1\r\nhost: 127.0.0.1.evil.example\r\n\r\n").status == 403);
    CHECK(send_raw(port, "GET /config.json HTTP/1.1\r\nHost:\r\n\r\n").status == 403);
    CHECK(send_raw(port, "GET /config.json HTTP/1.1\r\nHost: LocalHost:9000\r\n\r\n").status == 200);
    CHECK(send_raw(port, "GET /config.json HTTP/1.1\r\nHost: [::1]:9000\r\n\r\n").status == 200);
    CHECK(send_raw(port, "GET /config.json HTTP/1.0\r\n\r\n").status == 200);
  }

  SECTION("a connection that sends nothing does not hold up another request") {
    const int idle = connect_to(port, 5000);
    const int half = connect_to(port, 5000);
    REQUIRE(::send(half, "GET /index", 10, MSG_NOSIGNAL) == 10);  // a request never finished
    const auto start = Clock::now();
    const Reply r = request(port, "/config.json", "GET", 3000);
    CHECK(r.status == 200);
    CHECK(Clock::now() - start < std::chrono::seconds(2));
    ::close(idle);
    ::close(half);
  }

  // SIGTERM ends the server, by that signal.
  REQUIRE(::kill(child.pid(), SIGTERM) == 0);
  CHECK(child.wait(5000) == -SIGTERM);
  CHECK(child.stderr_text().empty());  // quiet without --verbose
}

TEST_CASE("view of a .plod stream serves it next to the original", "[tools][view]") {
  const std::string dir = test::temp_dir("view_stream");
  make_viewer(dir + "/viewer", true);
  const std::string stream = random_bytes(5000, 13), original = random_bytes(2000, 14);
  test::write_file(dir + "/figure.PLOD", stream);
  test::write_file(dir + "/figure.glb", original);
  Child child({"view", dir + "/figure.PLOD", "--original", dir + "/figure.glb", "--viewer-dir", dir + "/viewer", "--port", "0"},
              dir + "/stderr.txt");
  std::string line;
  const int port = start_server(child, &line);
  CAPTURE(line, child.stderr_text());
  REQUIRE(port > 0);
  const nlohmann::json config = nlohmann::json::parse(request(port, "/config.json").body);
  CHECK(config["baked"].is_null());
  CHECK(config["stream"]["kind"] == "plod");
  CHECK(config["stream"]["name"] == "figure.PLOD");
  CHECK(config["stream"]["url"] == "/files/stream/figure.PLOD");
  CHECK(config["original"]["url"] == "/files/original/figure.glb");
  const Reply r = request(port, "/files/stream/figure.PLOD");
  CHECK(r.status == 200);
  CHECK(r.header("content-type") == "application/octet-stream");
  CHECK(r.body == stream);
  CHECK(request(port, "/files/original/figure.glb").body == original);
  REQUIRE(::kill(child.pid(), SIGTERM) == 0);
  CHECK(child.wait(5000) == -SIGTERM);
}

TEST_CASE("view: usage errors, missing files, no viewer page, a port in use", "[tools][view]") {
  const std::string dir = test::temp_dir("view_errors");
  const std::string viewer = dir + "/viewer";
  make_viewer(viewer, true);
  make_viewer(dir + "/no_three", false);
  ::mkdir((dir + "/empty").c_str(), 0755);
  test::write_file(dir + "/a.glb", "glb");
  test::write_file(dir + "/s.plod", "plod");
  test::write_file(dir + "/a.obj", "obj");
  auto run = [&](std::vector<std::string> args, std::string* err = nullptr, std::string* out = nullptr) {
    Child child(args, dir + "/stderr.txt");
    const int code = child.wait(5000);
    if (err) *err = child.stderr_text();
    if (out) *out = child.stdout_text();
    return code;
  };
  std::string err, out;
  CHECK(run({"view", "--help"}, &err, &out) == 0);
  CHECK(out.find("--viewer-dir") != std::string::npos);
  CHECK(out.find("[8765]") != std::string::npos);

  CHECK(run({"view", dir + "/missing.glb", "--viewer-dir", viewer}, &err) == 1);
  CHECK(err.find("poselod: error: " + dir + "/missing.glb: ") == 0);
  CHECK(run({"view", dir + "/a.glb", "--original", dir + "/gone.gltf", "--viewer-dir", viewer}, &err) == 1);
  CHECK(err.find("gone.gltf") != std::string::npos);
  CHECK(run({"view", dir + "/a.glb", "--stream", dir + "/empty.plod", "--viewer-dir", viewer}, &err) == 1);
  CHECK(run({"view", dir + "/empty.glb", "--viewer-dir", viewer}, &err) == 1);  // no such file
  ::mkdir((dir + "/dir.glb").c_str(), 0755);
  CHECK(run({"view", dir + "/dir.glb", "--viewer-dir", viewer}, &err) == 1);
  CHECK(err.find("not a regular file") != std::string::npos);

  CHECK(run({"view", dir + "/s.plod", "--viewer-dir", viewer}, &err) == 2);
  CHECK(err.find("--original") != std::string::npos);
  CHECK(run({"view", dir + "/s.plod", "--original", dir + "/a.glb", "--stream", dir + "/s.plod"}, &err) == 2);
  CHECK(run({"view", dir + "/a.obj"}, &err) == 2);
  CHECK(run({"view", dir + "/a.glb", "--original", dir + "/a.obj"}, &err) == 2);
  CHECK(run({"view", dir + "/a.glb", "--stream", dir + "/a.glb"}, &err) == 2);
  CHECK(run({"view", dir + "/a.glb", "--frobnicate"}, &err) == 2);
  CHECK(err.find("--frobnicate") != std::string::npos);
  CHECK(run({"view", dir + "/a.glb", "--port", "65536"}, &err) == 2);
  CHECK(run({"view", dir + "/a.glb", "--port", "-1"}, &err) == 2);
  CHECK(run({"view"}, &err) == 2);
  CHECK(run({"view", dir + "/a.glb", dir + "/a.glb"}, &err) == 2);

  CHECK(run({"view", dir + "/a.glb", "--viewer-dir", dir + "/no_three", "--port", "0"}, &err) == 1);
  CHECK(err == "poselod: error: the viewer page needs three.js: run  npm ci --prefix " + dir + "/no_three\n");
  CHECK(run({"view", dir + "/a.glb", "--viewer-dir", dir + "/empty", "--port", "0"}, &err) == 1);
  CHECK(err.find(dir + "/empty") != std::string::npos);

  // A port another socket listens on.
  const int taken = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  REQUIRE(taken >= 0);
  sockaddr_in addr = {};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(::bind(taken, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0);
  REQUIRE(::listen(taken, 1) == 0);
  socklen_t len = sizeof(addr);
  REQUIRE(::getsockname(taken, reinterpret_cast<sockaddr*>(&addr), &len) == 0);
  const std::string port = std::to_string(ntohs(addr.sin_port));
  CHECK(run({"view", dir + "/a.glb", "--viewer-dir", viewer, "--port", port}, &err, &out) == 1);
  CHECK(err.find("127.0.0.1:" + port) != std::string::npos);
  CHECK(out.empty());
  ::close(taken);
}

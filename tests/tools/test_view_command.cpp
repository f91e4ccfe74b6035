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

#include <atomic>
#include <cctype>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/test_support.h"
#include "view/http_server.h"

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

// A socket on [::1] (IPv6 loopback); -1 when this machine has none.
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

Reply send_raw(int port, const std::string& request, int timeout_ms = 5000) {
  return send_on(connect_to(port, timeout_ms), request);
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

// Reads the address line of `poselod view ... --port 0`: the port, or 0; `base` gets the path
// the address ends in ("/TOKEN").
int start_server(Child& child, std::string* line, std::string* base) {
  if (!child.read_line(line, 10000)) return 0;
  const std::string prefix = "poselod: viewer at http://127.0.0.1:";
  if (line->compare(0, prefix.size(), prefix) != 0) return 0;
  const size_t slash = line->find('/', prefix.size()), end = line->find("/ ", prefix.size());
  if (slash == std::string::npos || end == std::string::npos || end <= slash) return 0;
  *base = line->substr(slash, end - slash);
  return std::atoi(line->c_str() + prefix.size());
}

// A viewer page folder as the real one is laid out, with files beside it that are not the
// page's own (a package.json, another npm package, hidden files), which must not be served.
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
    for (const char* d : {"/node_modules", "/node_modules/three", "/node_modules/three/build", "/node_modules/other"})
      ::mkdir((dir + d).c_str(), 0755);
    test::write_file(dir + "/node_modules/three/build/three.module.js", "export const REVISION = 'test';\n");
    test::write_file(dir + "/node_modules/three/package.json", "{\"name\": \"three\"}\n");
    test::write_file(dir + "/node_modules/other/index.js", "other\n");
  }
}

// `poselod view FILE` with a viewer page made in DIR/viewer, started and listening.
struct Served {
  std::unique_ptr<Child> child;
  std::string line, base;
  int port = 0;

  // SIGTERM ends the server, by that signal.
  void stop() {
    REQUIRE(::kill(child->pid(), SIGTERM) == 0);
    CHECK(child->wait(5000) == -SIGTERM);
  }
};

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

}  // namespace

TEST_CASE("view serves the page, config.json and the named files behind a token, and nothing else", "[tools][view]") {
  const std::string dir = test::temp_dir("view_serve");
  const std::string viewer = dir + "/viewer", models = dir + "/models", orig = dir + "/orig";
  make_viewer(viewer, true);
  ::mkdir(models.c_str(), 0755);
  ::mkdir(orig.c_str(), 0755);
  ::mkdir((models + "/subdir").c_str(), 0755);
  ::mkdir((models + "/tex").c_str(), 0755);
  const std::string gltf_name = "my model #1.gltf";
  // Buffers and images by relative URI (one percent-encoded, one through "./"), a data URI, one
  // out of the folder, one absolute, one through a symlink that leaves the folder.
  const std::string gltf =
      "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"uri\":\"sibling.bin\",\"byteLength\":1572864},"
      "{\"uri\":\"data:application/octet-stream;base64,AAAA\",\"byteLength\":3},{\"uri\":\"../secret.txt\",\"byteLength\":7},"
      "{\"uri\":\"" + dir + "/secret.txt\",\"byteLength\":7},{\"uri\":\"link.txt\",\"byteLength\":7}],"
      "\"images\":[{\"uri\":\"./tex/skin%20a.png\"},{\"uri\":\"inside.bin\"}]}\n";
  const std::string sibling = random_bytes(1572864, 11);  // 1.5 MB: streamed in several blocks
  const std::string orig_bytes = random_bytes(3000, 12);
  test::write_file(models + "/" + gltf_name, gltf);
  test::write_file(models + "/sibling.bin", sibling);
  test::write_file(models + "/tex/skin a.png", "png");
  test::write_file(models + "/unnamed.bin", "unnamed");  // in the folder, named by nothing
  test::write_file(orig + "/orig.glb", orig_bytes);
  test::write_file(orig + "/beside.txt", "beside");
  test::write_file(dir + "/secret.txt", "secret\n");
  REQUIRE(::symlink((dir + "/secret.txt").c_str(), (models + "/link.txt").c_str()) == 0);
  REQUIRE(::symlink("sibling.bin", (models + "/inside.bin").c_str()) == 0);

  Child child({"view", models + "/" + gltf_name, "--original", orig + "/orig.glb", "--viewer-dir", viewer, "--port", "0"},
              dir + "/stderr.txt");
  std::string line, base;
  const int port = start_server(child, &line, &base);
  CAPTURE(line, child.stderr_text());
  REQUIRE(port > 0);
  CHECK(line == "poselod: viewer at http://127.0.0.1:" + std::to_string(port) + base + "/ (Ctrl-C to stop)");
  // The token: 128 random bits as hex.
  REQUIRE(base.size() == 33);
  CHECK(base.find_first_not_of("0123456789abcdef", 1) == std::string::npos);

  SECTION("the page and the viewer's files") {
    const std::string index = test::read_file(viewer + "/index.html");
    for (const std::string& target : {base + "/", base + "/index.html"}) {
      CAPTURE(target);
      const Reply r = request(port, target);
      CHECK(r.status == 200);
      CHECK(r.body == index);
      CHECK(r.header("content-type") == "text/html; charset=utf-8");
      CHECK(r.header("content-length") == std::to_string(index.size()));
      CHECK(r.header("cache-control") == "no-cache");
      CHECK(r.header("connection") == "close");
    }
    Reply r = request(port, base + "/src/app.js?v=2#top");
    CHECK(r.status == 200);
    CHECK(r.body == test::read_file(viewer + "/src/app.js"));
    CHECK(r.header("content-type") == "text/javascript");
    r = request(port, base + "/viewer.css");
    CHECK(r.status == 200);
    CHECK(r.header("content-type") == "text/css");
    r = request(port, base + "/node_modules/three/build/three.module.js");
    CHECK(r.status == 200);
    CHECK(r.body == "export const REVISION = 'test';\n");
    r = request(port, base);  // the address without its final slash
    CHECK(r.status == 301);
    CHECK(r.header("location") == base + "/");
  }

  SECTION("config.json names each role by a URL relative to the page, null for the absent one") {
    const Reply r = request(port, base + "/config.json");
    REQUIRE(r.status == 200);
    CHECK(r.header("content-type") == "application/json");
    const nlohmann::json config = nlohmann::json::parse(r.body);
    CHECK(config["baked"]["name"] == gltf_name);
    CHECK(config["baked"]["kind"] == "gltf");
    CHECK(config["baked"]["url"] == "files/baked/my%20model%20%231.gltf");
    CHECK(config["original"]["name"] == "orig.glb");
    CHECK(config["original"]["kind"] == "glb");
    CHECK(config["original"]["url"] == "files/original/orig.glb");
    CHECK(config.contains("stream"));
    CHECK(config["stream"].is_null());
  }

  SECTION("the named files and what their glTF refers to, streamed whole; HEAD gives the length only") {
    Reply r = request(port, base + "/files/baked/my%20model%20%231.gltf");
    CHECK(r.status == 200);
    CHECK(r.body == gltf);
    CHECK(r.header("content-type") == "model/gltf+json");
    r = request(port, base + "/files/baked/sibling.bin");
    CHECK(r.status == 200);
    CHECK(r.header("content-type") == "application/octet-stream");
    CHECK(r.header("content-length") == std::to_string(sibling.size()));
    CHECK(r.body.size() == sibling.size());
    CHECK(r.body == sibling);
    r = request(port, base + "/files/baked/tex/skin%20a.png");
    CHECK(r.status == 200);
    CHECK(r.body == "png");
    r = request(port, base + "/files/baked/inside.bin");  // named by the glTF, a symlink that stays inside
    CHECK(r.status == 200);
    CHECK(r.body == sibling);
    r = request(port, base + "/files/original/orig.glb");
    CHECK(r.status == 200);
    CHECK(r.header("content-type") == "model/gltf-binary");
    CHECK(r.body == orig_bytes);
    r = request(port, base + "/files/baked/sibling.bin", "HEAD");
    CHECK(r.status == 200);
    CHECK(r.header("content-length") == std::to_string(sibling.size()));
    CHECK(r.body.empty());
  }

  SECTION("without the token nothing is served") {
    const std::string wrong = "/" + std::string(32, '0');
    for (const std::string& target :
         {std::string("/"), std::string("/index.html"), std::string("/config.json"), std::string("/files/baked/sibling.bin"),
          std::string("/src/app.js"), wrong + "/", wrong + "/config.json", base.substr(0, 32) + "/config.json",
          base + "0/config.json", base.substr(0, 32) + "x/config.json", std::string("http://127.0.0.1") + "/config.json"}) {
      CAPTURE(target);
      const Reply r = request(port, target);
      CHECK(r.status == 403);
      CHECK(r.body.find("secret") == std::string::npos);
    }
  }

  SECTION("other methods, files not named, paths out of the roots, hidden and missing files") {
    CHECK(request(port, base + "/", "POST").status == 405);
    CHECK(request(port, base + "/index.html", "PUT").status == 405);
    for (const char* rest :
         {"/../etc/passwd", "/%2e%2e/x", "/%2E%2E/%2e%2e/etc/passwd", "/files/baked/../secret.txt",
          "/files/baked/%2e%2e/secret.txt", "/files/baked/..%2fsecret.txt", "/files/baked/link.txt", "/files/baked/subdir",
          "/files/baked/subdir/", "/files/baked/", "/files/baked/unnamed.bin", "/files/original/beside.txt",
          "/files/baked/secret.txt", "/.hidden.txt", "/src/.hidden.js", "/sub/x.js", "/sub", "/sub/", "/package.json",
          "/node_modules/three/package.json", "/node_modules/other/index.js", "//index.html", "/a%00b",
          "/files%5Cbaked%5Csibling.bin", "/missing.js", "/src/missing.js", "/files/stream/missing.plod",
          "/files/original/sibling.bin"}) {
      CAPTURE(rest);
      const Reply r = request(port, base + rest);
      CHECK(r.status == 404);
      CHECK(r.body.find("secret") == std::string::npos);
    }
    CHECK(request(port, base + "/%zz").status == 400);
    CHECK(send_raw(port, "GET / HTTP/1.1\r\nX-Long: " + std::string(17000, 'a') + "\r\n\r\n").status == 431);
    CHECK(send_raw(port, "nonsense\r\n\r\n").status == 400);
  }

  SECTION("the request head is read by the RFC: versions, header syntax, one loopback Host") {
    const std::string get = "GET " + base + "/config.json ";
    // Only this machine's names in Host (a rebound foreign name is refused).
    CHECK(send_raw(port, get + "HTTP/1.1\r\nHost: evil.example:" + std::to_string(port) + "\r\n\r\n").status == 403);
    CHECK(send_raw(port, get + "HTTP/1.1\r\nhost: 127.0.0.1.evil.example\r\n\r\n").status == 403);
    CHECK(send_raw(port, get + "HTTP/1.1\r\nHost:\r\n\r\n").status == 403);
    CHECK(send_raw(port, get + "HTTP/1.1\r\nHost: 127.0.0.1:x\r\n\r\n").status == 403);
    CHECK(send_raw(port, get + "HTTP/1.1\r\nHost: LocalHost:9000\r\n\r\n").status == 200);
    CHECK(send_raw(port, get + "HTTP/1.1\r\nHost: [::1]:9000\r\n\r\n").status == 200);
    CHECK(send_raw(port, get + "HTTP/1.1\r\nX-A: 1\r\nHOST:  127.0.0.1 \r\n\r\n").status == 200);
    // A space before the colon, a second Host, none in HTTP/1.1, a folded line: malformed.
    CHECK(send_raw(port, get + "HTTP/1.1\r\nHost : evil.example\r\n\r\n").status == 400);
    CHECK(send_raw(port, get + "HTTP/1.1\r\nHost: 127.0.0.1\r\nHost : evil.example\r\n\r\n").status == 400);
    CHECK(send_raw(port, get + "HTTP/1.1\r\nHost: 127.0.0.1\r\nhost: evil.example\r\n\r\n").status == 400);
    CHECK(send_raw(port, get + "HTTP/1.1\r\n\r\n").status == 400);
    CHECK(send_raw(port, get + "HTTP/1.1\r\nHost: 127.0.0.1\r\n evil.example\r\n\r\n").status == 400);
    CHECK(send_raw(port, get + "HTTP/1.1\r\nHost: 127.0.0.1\r\nX-A\r\n\r\n").status == 400);
    CHECK(send_raw(port, get + "HTTP/1.1\r\nHost: 127.0.0.1\rX: y\r\n\r\n").status == 400);
    // HTTP/1.0 may leave Host out; other versions are not spoken.
    CHECK(send_raw(port, get + "HTTP/1.0\r\n\r\n").status == 200);
    CHECK(send_raw(port, get + "HTTP/1.9\r\nHost: 127.0.0.1\r\n\r\n").status == 505);
    CHECK(send_raw(port, get + "HTTP/2.0\r\nHost: 127.0.0.1\r\n\r\n").status == 505);
    CHECK(send_raw(port, get + "HTTP/1.10\r\nHost: 127.0.0.1\r\n\r\n").status == 400);
    CHECK(send_raw(port, get + "http/1.1\r\nHost: 127.0.0.1\r\n\r\n").status == 400);
    CHECK(send_raw(port, "GET  " + base + "/config.json HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n").status == 400);
    CHECK(send_raw(port, "G(T " + base + "/config.json HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n").status == 400);
  }

  SECTION("[::1] on the same port answers too, so no other program can take localhost there") {
    const int fd = ipv6_socket();
    if (fd < 0) {
      WARN("no IPv6 loopback on this machine: the [::1] listener is not checked");
    } else {
      set_timeouts(fd, 5000);
      sockaddr_in6 addr = {};
      addr.sin6_family = AF_INET6;
      addr.sin6_port = htons(uint16_t(port));
      addr.sin6_addr = in6addr_loopback;
      REQUIRE(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0);
      const Reply r = send_on(fd, "GET " + base + "/config.json HTTP/1.1\r\nHost: [::1]:" + std::to_string(port) + "\r\n\r\n");
      CHECK(r.status == 200);
      CHECK(nlohmann::json::parse(r.body)["original"]["name"] == "orig.glb");
    }
  }

  SECTION("a connection that sends nothing does not hold up another request") {
    const int idle = connect_to(port, 5000);
    const int half = connect_to(port, 5000);
    REQUIRE(::send(half, "GET /index", 10, MSG_NOSIGNAL) == 10);  // a request never finished
    const auto start = Clock::now();
    const Reply r = request(port, base + "/config.json", "GET", 3000);
    CHECK(r.status == 200);
    // Well before the 10 s a held-up request would wait for the idle ones' deadline, with room
    // for a busy machine.
    CHECK(Clock::now() - start < std::chrono::seconds(HttpServer::kRequestSeconds / 2));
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
  std::string line, base;
  const int port = start_server(child, &line, &base);
  CAPTURE(line, child.stderr_text());
  REQUIRE(port > 0);
  const nlohmann::json config = nlohmann::json::parse(request(port, base + "/config.json").body);
  CHECK(config["baked"].is_null());
  CHECK(config["stream"]["kind"] == "plod");
  CHECK(config["stream"]["name"] == "figure.PLOD");
  CHECK(config["stream"]["url"] == "files/stream/figure.PLOD");
  CHECK(config["original"]["url"] == "files/original/figure.glb");
  const Reply r = request(port, base + "/files/stream/figure.PLOD");
  CHECK(r.status == 200);
  CHECK(r.header("content-type") == "application/octet-stream");
  CHECK(r.body == stream);
  CHECK(request(port, base + "/files/original/figure.glb").body == original);
  // A second server beside it gets another token.
  Child other({"view", dir + "/figure.PLOD", "--original", dir + "/figure.glb", "--viewer-dir", dir + "/viewer", "--port", "0"},
              dir + "/stderr2.txt");
  std::string other_line, other_base;
  REQUIRE(start_server(other, &other_line, &other_base) > 0);
  CHECK(other_base != base);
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

  // A port another program holds on [::1] only: serving on 127.0.0.1 alone would let that
  // program answer for http://localhost:PORT/.
  const int taken6 = ipv6_socket();
  if (taken6 < 0) {
    WARN("no IPv6 loopback on this machine: the [::1] case is not checked");
  } else {
    REQUIRE(::listen(taken6, 1) == 0);
    sockaddr_in6 addr6 = {};
    socklen_t len6 = sizeof(addr6);
    REQUIRE(::getsockname(taken6, reinterpret_cast<sockaddr*>(&addr6), &len6) == 0);
    const std::string port6 = std::to_string(ntohs(addr6.sin6_port));
    CHECK(run({"view", dir + "/a.glb", "--viewer-dir", viewer, "--port", port6}, &err, &out) == 1);
    CHECK(err.find("[::1]:" + port6) != std::string::npos);
    CHECK(out.empty());
    ::close(taken6);
  }
}

TEST_CASE("view: a file swapped for a symlink while it is served never serves the link's target", "[tools][view]") {
  const std::string dir = test::temp_dir("view_race");
  const std::string viewer = dir + "/viewer", models = dir + "/models";
  ::mkdir(models.c_str(), 0755);
  const std::string good = "glTF good bytes\n", secret = "SECRET: the contents of another file\n";
  test::write_file(models + "/a.glb", good);
  test::write_file(dir + "/secret.txt", secret);
  Served server = serve_file(dir, models + "/a.glb");
  const int port = server.port;
  const std::string base = server.base;

  // Swaps PATH between a regular file with GOOD_BODY and a symlink to the secret, by renames (each
  // swap atomic, as an attacker's would be), until `stop`; then leaves the regular file.
  auto swapper = [&](const std::string& path, const std::string& good_body, std::atomic<bool>* stop, int* swaps) {
    const std::string link = path + ".link", file = path + ".file";
    while (!stop->load()) {
      ::unlink(link.c_str());
      if (::symlink((dir + "/secret.txt").c_str(), link.c_str()) == 0 && ::rename(link.c_str(), path.c_str()) == 0) ++*swaps;
      test::write_file(file, good_body);
      if (::rename(file.c_str(), path.c_str()) == 0) ++*swaps;
    }
  };
  // For a named file and for one of the page's own (a directory route), 1.5 s each.
  const std::pair<std::string, std::string> cases[] = {{models + "/a.glb", base + "/files/baked/a.glb"},
                                                       {viewer + "/src/app.js", base + "/src/app.js"}};
  for (const auto& [path, target] : cases) {
    CAPTURE(target);
    const std::string good_body = path == models + "/a.glb" ? good : test::read_file(viewer + "/src/app.js");
    std::atomic<bool> stop{false};
    int swaps = 0, served = 0, missing = 0, other = 0, leaked = 0;
    std::thread thread(swapper, path, good_body, &stop, &swaps);
    const auto end = Clock::now() + std::chrono::milliseconds(1500);
    while (Clock::now() < end) {
      const Reply r = request(port, target);
      if (r.body.find("SECRET") != std::string::npos) ++leaked;
      if (r.status == 200 && r.body == good_body) ++served;
      else if (r.status == 404) ++missing;
      else ++other;
    }
    stop = true;
    thread.join();
    CAPTURE(swaps, served, missing, other);
    CHECK(leaked == 0);
    CHECK(other == 0);      // every answer is the file or 404 (the symlink refused)
    CHECK(swaps > 100);     // the race was run
    CHECK(served > 0);
    CHECK(request(port, target).body == good_body);
  }
  server.stop();
}

TEST_CASE("view: 200 idle and 64 slow connections do not keep others out", "[tools][view]") {
  const std::string dir = test::temp_dir("view_slow");
  test::write_file(dir + "/a.glb", "glb bytes\n");
  Served server = serve_file(dir, dir + "/a.glb");
  const int port = server.port;
  const std::string base = server.base;
  std::vector<int> idle, slow;
  for (int i = 0; i < 200; ++i) idle.push_back(connect_to(port, 5000));
  const std::string partial = "GET " + base + "/config.json HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ";
  for (int i = 0; i < 64; ++i) {
    slow.push_back(connect_to(port, 5000));
    (void)::send(slow.back(), partial.data(), partial.size(), MSG_NOSIGNAL);
  }
  // The slow ones send a byte every 100 ms (as one that holds its slot by trickling would),
  // while normal requests are made; each must be answered, and soon.
  std::mutex mutex;
  std::condition_variable done;
  bool stop = false;
  std::thread trickle([&] {
    std::unique_lock<std::mutex> lock(mutex);
    do {
      for (int fd : slow) (void)::send(fd, "a", 1, MSG_NOSIGNAL | MSG_DONTWAIT);
    } while (!done.wait_for(lock, std::chrono::milliseconds(100), [&] { return stop; }));
  });
  int answered = 0;
  for (int i = 0; i < 30; ++i) {
    const auto start = Clock::now();
    const Reply r = request(port, base + (i % 2 ? "/config.json" : "/files/baked/a.glb"), "GET", 5000);
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - start).count();
    CAPTURE(i, r.status, ms);
    CHECK(r.status == 200);
    CHECK(ms < HttpServer::kRequestSeconds * 1000 / 2);  // not waiting for a slot to time out
    answered += r.status == 200;
  }
  {
    std::lock_guard<std::mutex> lock(mutex);
    stop = true;
  }
  done.notify_all();
  trickle.join();
  CHECK(answered == 30);
  // The idle and slow connections were closed to make room (the oldest first): most of them
  // see the server's close.
  int closed = 0;
  for (int fd : idle) {
    pollfd p = {fd, POLLIN, 0};
    char c;
    if (::poll(&p, 1, 0) == 1 && ::recv(fd, &c, 1, MSG_DONTWAIT) <= 0) ++closed;
    ::close(fd);
  }
  for (int fd : slow) ::close(fd);
  CHECK(closed >= 200 - HttpServer::kMaxConnections);
  CHECK(request(port, base + "/config.json").status == 200);
  server.stop();
}

TEST_CASE("view: a request head must arrive whole within the deadline, trickled or not", "[tools][view]") {
  const std::string dir = test::temp_dir("view_deadline");
  test::write_file(dir + "/a.glb", "glb bytes\n");
  Served server = serve_file(dir, dir + "/a.glb");
  const int port = server.port;
  const std::string base = server.base;
  // One byte every 200 ms never finishes a head: the server closes it at its deadline (10 s
  // after the connection), although no single wait is long.
  const int fd = connect_to(port, 1000);
  const auto start = Clock::now();
  const std::string head = "GET " + base + "/config.json HTTP/1.1\r\nX-Trickle: ";
  (void)::send(fd, head.data(), head.size(), MSG_NOSIGNAL);
  bool closed = false;
  while (!closed && Clock::now() - start < std::chrono::seconds(20)) {
    if (::send(fd, "a", 1, MSG_NOSIGNAL) != 1) closed = true;
    pollfd p = {fd, POLLIN, 0};
    if (::poll(&p, 1, 200) == 1) {
      char buf[64];
      if (::recv(fd, buf, sizeof(buf), MSG_DONTWAIT) <= 0) closed = true;
    }
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  ::close(fd);
  CAPTURE(seconds);
  CHECK(closed);
  CHECK(seconds >= HttpServer::kRequestSeconds - 1);
  CHECK(seconds < HttpServer::kRequestSeconds + 5);
  server.stop();
}

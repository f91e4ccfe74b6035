// SPDX-License-Identifier: MIT
// `poselod view`: the localhost server for the browser viewer, run as a child process and
// spoken to over sockets: the page, config.json, the role files (streamed), path checks, the
// request head's syntax, an idle connection that must not block others, SIGTERM; and the usage
// and bad-input exits. Clients that attack the server: test_view_hostile_clients.cpp.
#include <catch2/catch.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/test_support.h"
#include "view/http_server.h"
#include "view_client.h"

using namespace poselod;
using namespace poselod::test;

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
    r = request(port, base + "/node_modules/fzstd/esm/index.mjs");  // the stream's decoder, that file only
    CHECK(r.status == 200);
    CHECK(r.header("content-type") == "text/javascript");
    CHECK(request(port, base + "/node_modules/fzstd/package.json").status == 404);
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
  CHECK(err == "poselod: error: the viewer page needs three.js and fzstd: run  npm ci --prefix " + dir + "/no_three\n");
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

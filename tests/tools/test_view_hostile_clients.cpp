// SPDX-License-Identifier: MIT
// `poselod view` against clients that attack it: a file swapped for a symlink while it is
// served, idle and trickling connections that try to take every slot, a request head sent a
// byte at a time past the deadline.
#include <catch2/catch.hpp>

#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "support/test_support.h"
#include "view/http_server.h"
#include "view_client.h"

using namespace poselod;
using namespace poselod::test;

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

// SPDX-License-Identifier: MIT
#pragma once

// A small HTTP/1.1 static-file server for the browser viewer, on 127.0.0.1 only (POSIX sockets).
//
// Routes, registered before listen() and not changed after:
//   add_memory(PATH, BODY, TYPE)   the exact path PATH answers with BODY (Content-Type TYPE);
//   add_file(PATH, FILE)           the exact path PATH answers with the file FILE;
//   add_directory(PREFIX, ROOT)    a path starting with PREFIX (which ends in '/') answers with
//                                  the file ROOT/REST; the longest matching prefix wins.
// Exact routes are looked up first. Each request's target is percent-decoded and its query string
// dropped; for directory routes a path with a ".." component, a NUL, a backslash, or an empty or
// hidden (starting with '.') component is refused, the file is resolved with realpath and must
// lie inside ROOT (a symlink out of the root is refused) and be a regular file. Refused and
// missing files are 404.
//
// Responses: GET and HEAD only (others 405); a request head over 16 KiB is 431; a Host header
// other than 127.0.0.1, localhost or [::1] (any port) is 403, so a page elsewhere cannot read
// the files by pointing its own name at 127.0.0.1 (DNS rebinding); every response
// carries Content-Type (by extension, see content_type_for), Content-Length,
// "Cache-Control: no-store" and "Connection: close", and the connection is closed after it.
// File bodies are streamed in blocks, so files of any size are served in bounded memory.
//
// Each accepted connection is handled on its own detached thread (at most kMaxConnections at
// once; more are answered 503) with 10 s receive and send timeouts, so a client that connects and
// never sends a request (a browser's speculative preconnect) holds only its own thread. Writes use
// MSG_NOSIGNAL: a client that goes away never raises SIGPIPE.

#include <memory>
#include <string>

namespace poselod {

// The file name's extension after its last '.', lower-cased; empty when it has none.
std::string extension_of(const std::string& path);

// "text/html; charset=utf-8" for .html, ... (case-insensitive); application/octet-stream for
// anything unknown.
std::string content_type_for(const std::string& path);

// Percent-encodes everything but the unreserved characters (A-Z a-z 0-9 - . _ ~), for one path
// component of a URL.
std::string percent_encode(const std::string& component);

// The absolute path with symlinks resolved (realpath), empty when it does not exist.
std::string real_path(const std::string& path);

class HttpServer {
 public:
  static constexpr int kMaxConnections = 64;

  HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;
  ~HttpServer();

  void add_memory(const std::string& path, std::string body, std::string content_type);
  void add_file(const std::string& path, const std::string& file);
  // False (with a message) when ROOT is not a directory.
  bool add_directory(const std::string& prefix, const std::string& root, std::string* error);

  // One line per request on stderr ("poselod: view: GET /x 200 1234").
  void set_verbose(bool verbose);

  // Binds 127.0.0.1:PORT (0: any free port) and listens. False with a message naming the port
  // when the port cannot be bound (in use, not permitted).
  bool listen(int port, std::string* error);
  // The bound port, after listen().
  int port() const { return port_; }

  // Accepts and answers connections until the process ends; returns only if accepting fails
  // for good (the message in `error`).
  bool serve(std::string* error);

 private:
  struct State;  // routes and the connection count, shared with the connection threads
  std::shared_ptr<State> state_;
  int listen_fd_ = -1;
  int port_ = 0;
};

}  // namespace poselod

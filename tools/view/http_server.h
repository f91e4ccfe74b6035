// SPDX-License-Identifier: MIT
#pragma once

// A small HTTP/1.1 static-file server for the browser viewer, on the loopback only (POSIX
// sockets): 127.0.0.1 and, where the machine has IPv6, [::1] on the same port, so that no other
// program can answer for "localhost" on that port in its place.
//
// Routes, registered before listen() and not changed after; a path is served only when a route
// names it:
//   add_memory(PATH, BODY, TYPE)   the exact path PATH answers with BODY (Content-Type TYPE);
//   add_file(PATH, FILE)           the exact path PATH answers with the file FILE. FILE's folder
//                                  is opened now (symlinks in FILE resolved now: the caller
//                                  named it); each request opens FILE's name in that folder
//                                  without following a symlink, so swapping FILE for a symlink
//                                  while the server runs serves nothing;
//   add_directory(PREFIX, ROOT)    a path starting with PREFIX (which ends in '/') answers with
//                                  the file ROOT/REST, opened beneath ROOT's descriptor one
//                                  component at a time with no symlink allowed anywhere
//                                  (served_files.h); REST with an empty, hidden (starting with
//                                  '.') component, a NUL or a backslash is refused. The longest
//                                  matching prefix wins.
// Exact routes are looked up first. Each request's target is percent-decoded and its query string
// dropped. Refused and missing files are 404. With set_token(T), every route is served under
// "/T/" (add_file("/x", ...) answers "/T/x"), "/T" is redirected to "/T/" and any other path is
// 403: the address the command prints carries T, and other local users, who cannot see it, get
// nothing.
//
// Requests: the head is parsed strictly (http_request.h: 400 for a malformed line, a space
// before a header's colon, two Host headers or none in HTTP/1.1; 505 for versions other than
// 1.0 and 1.1); a head over 16 KiB is 431; a Host other than 127.0.0.1, localhost or [::1] (any
// port) is 403 (DNS rebinding); GET and HEAD only (others 405). Every response carries
// Content-Type (by extension, see content_type_for), Content-Length, "Cache-Control: no-cache"
// (the browser asks again each time, so a file baked anew is shown anew; not "no-store", for
// which Chromium reports a fetch read through a stream reader as aborted although its whole body
// arrived) and "Connection: close", and the connection is closed after it. File bodies are
// streamed in blocks, so files of any size are served in bounded memory.
//
// Connections: each is handled on its own detached thread, at most kMaxConnections at once. A
// request head must arrive whole within kRequestSeconds of the connection (a deadline for the
// whole head, not per receive, so a client that sends a byte now and then is cut at the same
// time as one that sends nothing); a body send that makes no progress for kRequestSeconds ends
// the connection. When every slot is taken, a new connection closes the slowest one to make
// room: one that is only draining after its response, else the oldest that has not sent a whole
// request head (an idle preconnect or a slow sender), else a body download slower than
// kSlowBytesPerSecond after 2 s; with none of those (all slots sending at speed) it is answered
// 503. Writes use MSG_NOSIGNAL: a client that goes away never raises SIGPIPE.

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

// Decodes %XX escapes into `out`; false when a '%' is not followed by two hex digits.
bool percent_decode(const std::string& in, std::string* out);

// The absolute path with symlinks resolved (realpath), empty when it does not exist.
std::string real_path(const std::string& path);

class HttpServer {
 public:
  static constexpr int kMaxConnections = 64;
  static constexpr int kRequestSeconds = 10;
  static constexpr unsigned kSlowBytesPerSecond = 16 * 1024;

  HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;
  ~HttpServer();

  // The path component every request must start with (letters and digits; empty: none).
  void set_token(const std::string& token);

  void add_memory(const std::string& path, std::string body, std::string content_type);
  // False (with a message naming FILE) when FILE's folder cannot be opened.
  bool add_file(const std::string& path, const std::string& file, std::string* error);
  // False (with a message) when ROOT is not a directory.
  bool add_directory(const std::string& prefix, const std::string& root, std::string* error);

  // One line per request on stderr ("poselod: view: GET /x 200 1234").
  void set_verbose(bool verbose);

  // Binds 127.0.0.1:PORT and [::1]:PORT (0: a free port, the same on both) and listens. False
  // with a message naming the address when a port cannot be bound (in use, not permitted).
  // [::1] is left out only where the machine has no IPv6 loopback (nothing can take it then).
  bool listen(int port, std::string* error);
  // The bound port, after listen().
  int port() const { return port_; }

  // Accepts and answers connections until the process ends; returns only if accepting fails
  // for good (the message in `error`).
  bool serve(std::string* error);

 private:
  struct State;  // routes and connection slots, shared with the connection threads
  std::shared_ptr<State> state_;
  int listen_fd_[2] = {-1, -1};  // IPv4, IPv6
  int port_ = 0;
};

}  // namespace poselod

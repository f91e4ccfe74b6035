// SPDX-License-Identifier: MIT
#include "http_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdint>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

namespace poselod {

namespace {

constexpr size_t kMaxHead = 16 * 1024;
constexpr size_t kBlock = 256 * 1024;
constexpr int kTimeoutSeconds = 10;

struct Route {
  enum Kind { kMemory, kFile, kDirectory } kind = kMemory;
  std::string path;          // exact path, or the prefix of a directory route
  std::string body, type;    // kMemory
  std::string target;        // kFile: the file; kDirectory: the root (realpath, ending in '/')
};

struct Response {
  int status = 200;
  std::string type, extra_headers, body;  // body: for statuses other than a served file
  int file = -1;                          // an open regular file to send
  uint64_t file_size = 0;
};

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// For the log: control and non-ASCII bytes of a request shown as '?'.
std::string printable(std::string s) {
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
  return s;
}

const char* reason(int status) {
  switch (status) {
    case 200: return "OK";
    case 400: return "Bad Request";
    case 403: return "Forbidden";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 431: return "Request Header Fields Too Large";
    case 500: return "Internal Server Error";
    case 503: return "Service Unavailable";
    case 505: return "HTTP Version Not Supported";
    default: return "Error";
  }
}

Response error_response(int status) {
  Response r;
  r.status = status;
  r.type = "text/plain; charset=utf-8";
  r.body = std::to_string(status) + " " + reason(status) + "\n";
  if (status == 405) r.extra_headers = "Allow: GET, HEAD\r\n";
  return r;
}

std::string response_head(const Response& r, uint64_t length) {
  return "HTTP/1.1 " + std::to_string(r.status) + " " + reason(r.status) + "\r\nContent-Type: " + r.type +
         "\r\nContent-Length: " + std::to_string(length) + "\r\nCache-Control: no-store\r\nConnection: close\r\n" +
         r.extra_headers + "\r\n";
}

bool send_all(int fd, const char* data, size_t size) {
  while (size > 0) {
    const ssize_t n = ::send(fd, data, size, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;  // error, or the send timeout passed without progress
    data += n;
    size -= size_t(n);
  }
  return true;
}

void set_timeouts(int fd, int seconds) {
  timeval tv = {};
  tv.tv_sec = seconds;
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof(tv));
}

// Ends the connection gracefully: the response is sent with a FIN, and what the client still
// sends is read (briefly) so the close does not turn into a reset that could cut the response.
void finish(int fd) {
  ::shutdown(fd, SHUT_WR);
  set_timeouts(fd, 1);
  char buf[4096];
  size_t drained = 0;
  while (drained < kMaxHead * 16) {
    const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    drained += size_t(n);
  }
  ::close(fd);
}

enum class HeadResult { kOk, kTooLarge, kGone };

// Reads up to the blank line that ends the request head; `head` excludes it.
HeadResult read_head(int fd, std::string* head) {
  std::string buf;
  char chunk[4096];
  for (;;) {
    const size_t end = buf.find("\r\n\r\n");
    if (end != std::string::npos) {
      if (end + 4 > kMaxHead) return HeadResult::kTooLarge;
      *head = buf.substr(0, end);
      return HeadResult::kOk;
    }
    if (buf.size() >= kMaxHead) return HeadResult::kTooLarge;
    const ssize_t n = ::recv(fd, chunk, std::min(sizeof(chunk), kMaxHead + 4 - buf.size()), 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return HeadResult::kGone;  // closed, failed, or idle past the receive timeout
    buf.append(chunk, size_t(n));
  }
}

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool percent_decode(const std::string& in, std::string* out) {
  out->clear();
  for (size_t i = 0; i < in.size(); ++i) {
    if (in[i] != '%') {
      *out += in[i];
      continue;
    }
    if (i + 2 >= in.size()) return false;
    const int hi = hex_digit(in[i + 1]), lo = hex_digit(in[i + 2]);
    if (hi < 0 || lo < 0) return false;
    *out += char(hi * 16 + lo);
    i += 2;
  }
  return true;
}

// Every component after the leading '/' is non-empty and not hidden (which also refuses "." and
// ".."); no NUL and no backslash anywhere.
bool safe_path(const std::string& path) {
  if (path.empty() || path[0] != '/') return false;
  if (path.find('\0') != std::string::npos || path.find('\\') != std::string::npos) return false;
  size_t start = 1;
  for (;;) {
    const size_t slash = path.find('/', start);
    const std::string part = path.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (part.empty() || part[0] == '.') return false;
    if (slash == std::string::npos) return true;
    start = slash + 1;
  }
}

// The Host header names this machine (127.0.0.1, localhost or [::1], any port) or is absent. A
// page elsewhere that rebinds its own name to 127.0.0.1 sends its name, and is refused.
bool local_host(const std::string& head) {
  for (size_t at = head.find("\r\n"); at != std::string::npos;) {
    const size_t start = at + 2, eol = head.find("\r\n", start);
    const std::string line = head.substr(start, eol == std::string::npos ? std::string::npos : eol - start);
    at = eol;
    if (line.size() < 5 || lower(line.substr(0, 5)) != "host:") continue;
    const size_t b = line.find_first_not_of(" \t", 5), e = line.find_last_not_of(" \t");
    if (b == std::string::npos) return false;
    std::string host = lower(line.substr(b, e + 1 - b));
    const size_t port = host[0] == '[' ? host.find("]:") : host.rfind(':');
    if (port != std::string::npos) host.resize(host[0] == '[' ? port + 1 : port);
    return host == "127.0.0.1" || host == "localhost" || host == "[::1]";
  }
  return true;
}

// Opens `path` when it is a regular file (never blocking on a FIFO or a device).
bool open_regular(const std::string& path, Response* r) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) return false;
  struct stat st;
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return false;
  }
  r->status = 200;
  r->file = fd;
  r->file_size = uint64_t(st.st_size);
  r->type = content_type_for(path);
  return true;
}

}  // namespace

std::string real_path(const std::string& path) {
  char* resolved = ::realpath(path.c_str(), nullptr);
  if (!resolved) return std::string();
  std::string out(resolved);
  std::free(resolved);
  return out;
}

struct HttpServer::State {
  std::vector<Route> routes;
  bool verbose = false;
  mutable std::atomic<int> active{0};  // connections being handled

  Response route(const std::string& method, const std::string& target) const;
  void handle(int fd) const;
};

Response HttpServer::State::route(const std::string& method, const std::string& target) const {
  if (method != "GET" && method != "HEAD") return error_response(405);
  std::string raw = target;
  if (!raw.empty() && raw[0] != '/') {  // absolute form: http://host/path
    const size_t scheme = raw.find("://");
    if (scheme == std::string::npos) return error_response(400);
    const size_t slash = raw.find('/', scheme + 3);
    raw = slash == std::string::npos ? std::string("/") : raw.substr(slash);
  }
  raw = raw.substr(0, raw.find_first_of("?#"));
  std::string path;
  if (!percent_decode(raw, &path)) return error_response(400);

  for (const Route& r : routes) {
    if (r.kind == Route::kDirectory || r.path != path) continue;
    if (r.kind == Route::kMemory) {
      Response out;
      out.type = r.type;
      out.body = r.body;
      return out;
    }
    Response out;
    return open_regular(r.target, &out) ? out : error_response(404);
  }

  if (!safe_path(path)) return error_response(404);
  const Route* best = nullptr;
  for (const Route& r : routes)
    if (r.kind == Route::kDirectory && path.compare(0, r.path.size(), r.path) == 0 &&
        (!best || r.path.size() > best->path.size()))
      best = &r;
  if (!best) return error_response(404);
  const std::string resolved = real_path(best->target + path.substr(best->path.size()));
  if (resolved.size() <= best->target.size() || resolved.compare(0, best->target.size(), best->target) != 0)
    return error_response(404);  // missing, or outside the root (a symlink out of it)
  Response out;
  return open_regular(resolved, &out) ? out : error_response(404);
}

void HttpServer::State::handle(int fd) const {
  set_timeouts(fd, kTimeoutSeconds);
  std::string head;
  const HeadResult got = read_head(fd, &head);
  if (got == HeadResult::kGone) {
    ::close(fd);
    return;
  }
  std::string method, target;
  Response r;
  if (got == HeadResult::kTooLarge) {
    r = error_response(431);
  } else {
    const std::string line = head.substr(0, head.find("\r\n"));
    const size_t a = line.find(' '), b = a == std::string::npos ? a : line.find(' ', a + 1);
    if (a == std::string::npos || b == std::string::npos || line.find(' ', b + 1) != std::string::npos || a == 0 ||
        b == a + 1) {
      r = error_response(400);
    } else {
      method = line.substr(0, a);
      target = line.substr(a + 1, b - a - 1);
      const std::string version = line.substr(b + 1);
      if (version.compare(0, 5, "HTTP/") != 0)
        r = error_response(400);
      else if (version.compare(0, 7, "HTTP/1.") != 0)
        r = error_response(505);
      else
        r = local_host(head) ? route(method, target) : error_response(403);
    }
  }

  const uint64_t length = r.file >= 0 ? r.file_size : uint64_t(r.body.size());
  const std::string header = response_head(r, length);
  bool ok = send_all(fd, header.data(), header.size());
  if (ok && method != "HEAD") {
    if (r.file < 0) {
      ok = send_all(fd, r.body.data(), r.body.size());
    } else {
      std::vector<char> block(size_t(std::min<uint64_t>(kBlock, std::max<uint64_t>(length, 1))));
      for (uint64_t left = length; ok && left > 0;) {
        const ssize_t n = ::read(r.file, block.data(), size_t(std::min<uint64_t>(left, block.size())));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
          ok = false;  // the file shrank while being sent: end the connection short
          break;
        }
        ok = send_all(fd, block.data(), size_t(n));
        left -= uint64_t(n);
      }
    }
  }
  if (r.file >= 0) ::close(r.file);
  if (verbose)
    std::fprintf(stderr, "poselod: view: %s %s %d %llu%s\n", method.empty() ? "-" : printable(method).c_str(),
                 target.empty() ? "-" : printable(target).c_str(), r.status, static_cast<unsigned long long>(length),
                 ok ? "" : " (cut short)");
  if (ok)
    finish(fd);
  else
    ::close(fd);
}

std::string extension_of(const std::string& path) {
  const size_t slash = path.rfind('/');
  const size_t dot = path.rfind('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return std::string();
  return lower(path.substr(dot + 1));
}

std::string content_type_for(const std::string& path) {
  static const std::pair<const char*, const char*> kTypes[] = {
      {"html", "text/html; charset=utf-8"}, {"js", "text/javascript"},
      {"mjs", "text/javascript"},          {"css", "text/css"},
      {"json", "application/json"},        {"glb", "model/gltf-binary"},
      {"gltf", "model/gltf+json"},         {"bin", "application/octet-stream"},
      {"plod", "application/octet-stream"}, {"png", "image/png"},
      {"jpg", "image/jpeg"},               {"jpeg", "image/jpeg"},
      {"wasm", "application/wasm"},        {"svg", "image/svg+xml"},
      {"ktx2", "image/ktx2"},              {"webp", "image/webp"}};
  const std::string ext = extension_of(path);
  for (const auto& t : kTypes)
    if (ext == t.first) return t.second;
  return "application/octet-stream";
}

std::string percent_encode(const std::string& component) {
  static const char* kHex = "0123456789ABCDEF";
  std::string out;
  for (char ch : component) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~') {
      out += ch;
    } else {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  return out;
}

HttpServer::HttpServer() : state_(std::make_shared<State>()) {}

HttpServer::~HttpServer() {
  if (listen_fd_ >= 0) ::close(listen_fd_);
}

void HttpServer::set_verbose(bool verbose) { state_->verbose = verbose; }

void HttpServer::add_memory(const std::string& path, std::string body, std::string content_type) {
  Route r;
  r.kind = Route::kMemory;
  r.path = path;
  r.body = std::move(body);
  r.type = std::move(content_type);
  state_->routes.push_back(std::move(r));
}

void HttpServer::add_file(const std::string& path, const std::string& file) {
  Route r;
  r.kind = Route::kFile;
  r.path = path;
  r.target = file;
  state_->routes.push_back(std::move(r));
}

bool HttpServer::add_directory(const std::string& prefix, const std::string& root, std::string* error) {
  std::string resolved = real_path(root);
  struct stat st;
  if (resolved.empty() || ::stat(resolved.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    *error = root + ": not a directory";
    return false;
  }
  if (resolved.back() != '/') resolved += '/';
  Route r;
  r.kind = Route::kDirectory;
  r.path = prefix.empty() || prefix.back() != '/' ? prefix + "/" : prefix;
  r.target = resolved;
  state_->routes.push_back(std::move(r));
  return true;
}

bool HttpServer::listen(int port, std::string* error) {
  const std::string where = "127.0.0.1:" + std::to_string(port);
  if (port < 0 || port > 65535) {
    *error = "port " + std::to_string(port) + " is out of range";
    return false;
  }
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    *error = std::string("cannot create a socket: ") + std::strerror(errno);
    return false;
  }
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));  // restarts within TIME_WAIT
  sockaddr_in addr = {};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(uint16_t(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 || ::listen(fd, 64) != 0) {
    *error = "cannot listen on " + where + ": " + std::strerror(errno);
    ::close(fd);
    return false;
  }
  socklen_t len = sizeof(addr);
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    *error = "cannot listen on " + where + ": " + std::strerror(errno);
    ::close(fd);
    return false;
  }
  if (listen_fd_ >= 0) ::close(listen_fd_);
  listen_fd_ = fd;
  port_ = ntohs(addr.sin_port);
  return true;
}

bool HttpServer::serve(std::string* error) {
  if (listen_fd_ < 0) {
    *error = "the server is not listening";
    return false;
  }
  const std::shared_ptr<const State> state = state_;
  for (;;) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) {
      const int e = errno;
      if (e == EINTR || e == ECONNABORTED || e == EPROTO || e == EPERM || e == ENETDOWN || e == EHOSTUNREACH)
        continue;
      if (e == EMFILE || e == ENFILE || e == ENOBUFS || e == ENOMEM) {  // wait for connections to end
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        continue;
      }
      *error = std::string("cannot accept connections: ") + std::strerror(e);
      return false;
    }
    if (state_->active.fetch_add(1) >= kMaxConnections) {
      state_->active.fetch_sub(1);
      set_timeouts(fd, 1);
      const Response r = error_response(503);
      const std::string reply = response_head(r, r.body.size()) + r.body;
      (void)send_all(fd, reply.data(), reply.size());
      ::close(fd);
      continue;
    }
    try {
      std::thread([state, fd] {
        state->handle(fd);
        state->active.fetch_sub(1);
      }).detach();
    } catch (const std::system_error&) {  // no thread to be had: refuse this one
      state_->active.fetch_sub(1);
      ::close(fd);
    }
  }
}

}  // namespace poselod

// SPDX-License-Identifier: MIT
#include "http_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "http_request.h"
#include "served_files.h"

namespace poselod {

namespace {

using Clock = std::chrono::steady_clock;

constexpr size_t kMaxHead = 16 * 1024;
constexpr size_t kBlock = 256 * 1024;
constexpr int kDrainMilliseconds = 1000;
constexpr int kSlowAfterMilliseconds = 2000;
// Connections being handled at most: the slots, and as many again whose thread is ending after
// it was closed to make room.
constexpr int kSlots = 2 * HttpServer::kMaxConnections;

struct Route {
  enum Kind { kMemory, kFile, kDirectory } kind = kMemory;
  std::string path;                      // exact path, or the prefix of a directory route
  std::string body, type;                // kMemory
  std::shared_ptr<DirectoryHandle> dir;  // kFile: the file's folder; kDirectory: the root
  std::string name;                      // kFile: the file's name in `dir`
};

struct Response {
  int status = 200;
  std::string type, extra_headers, body;  // body: for statuses other than a served file
  int file = -1;                          // an open regular file to send
  uint64_t file_size = 0;
};

// What a connection is doing, for choosing which one to close when every slot is taken.
enum Phase : int { kFree, kHead, kBody, kDraining };

struct Slot {
  int fd = -1;           // guarded by State::mutex
  bool closed = false;   // guarded: shut down to make room
  int64_t started = 0;   // guarded: ms on the steady clock, when the connection was accepted
  std::atomic<int> phase{kFree};
  std::atomic<int64_t> body_started{0};
  std::atomic<uint64_t> sent{0};
};

int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now().time_since_epoch()).count();
}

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
    case 301: return "Moved Permanently";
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
         "\r\nContent-Length: " + std::to_string(length) + "\r\nCache-Control: no-cache\r\nConnection: close\r\n" +
         r.extra_headers + "\r\n";
}

bool send_all(int fd, const char* data, size_t size, std::atomic<uint64_t>* sent = nullptr) {
  while (size > 0) {
    const ssize_t n = ::send(fd, data, size, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;  // error, closed to make room, or no progress within the send timeout
    data += n;
    size -= size_t(n);
    if (sent) sent->fetch_add(uint64_t(n), std::memory_order_relaxed);
  }
  return true;
}

void set_send_timeout(int fd, int seconds) {
  timeval tv = {};
  tv.tv_sec = seconds;
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof(tv));
}

// Waits until `fd` is readable or `deadline` (ms on the steady clock) passes; false on timeout.
bool wait_readable(int fd, int64_t deadline) {
  for (;;) {
    const int64_t left = deadline - now_ms();
    if (left <= 0) return false;
    pollfd p = {fd, POLLIN, 0};
    const int r = ::poll(&p, 1, int(std::min<int64_t>(left, 60000)));
    if (r > 0) return true;
    if (r < 0 && errno != EINTR) return false;
  }
}

// Ends the connection gracefully: the response is sent with a FIN, and what the client still
// sends is read (briefly) so the close does not turn into a reset that could cut the response.
void drain(int fd) {
  ::shutdown(fd, SHUT_WR);
  const int64_t deadline = now_ms() + kDrainMilliseconds;
  char buf[4096];
  size_t drained = 0;
  while (drained < kMaxHead * 16 && wait_readable(fd, deadline)) {
    const ssize_t n = ::recv(fd, buf, sizeof(buf), MSG_DONTWAIT);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n <= 0) break;
    drained += size_t(n);
  }
}

enum class HeadResult { kOk, kTooLarge, kGone };

// Reads up to the blank line that ends the request head, by `deadline` for the whole head;
// `head` excludes the blank line.
HeadResult read_head(int fd, int64_t deadline, std::string* head) {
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
    if (!wait_readable(fd, deadline)) return HeadResult::kGone;  // the whole head took too long
    const ssize_t n = ::recv(fd, chunk, std::min(sizeof(chunk), kMaxHead + 4 - buf.size()), MSG_DONTWAIT);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n <= 0) return HeadResult::kGone;  // closed, failed, or shut down to make room
    buf.append(chunk, size_t(n));
  }
}

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Every component of the relative path REST is non-empty and not hidden (which also refuses "."
// and ".."); no NUL and no backslash anywhere.
bool safe_relative_path(const std::string& rest) {
  if (rest.empty() || rest.find('\0') != std::string::npos || rest.find('\\') != std::string::npos) return false;
  size_t start = 0;
  for (;;) {
    const size_t slash = rest.find('/', start);
    const std::string part = rest.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (part.empty() || part[0] == '.') return false;
    if (slash == std::string::npos) return true;
    start = slash + 1;
  }
}

// A 200 response for the open regular file `fd` (closed on failure).
bool file_response(int fd, const std::string& name, Response* r) {
  if (fd < 0) return false;
  struct stat st;
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return false;
  }
  r->status = 200;
  r->file = fd;
  r->file_size = uint64_t(st.st_size);
  r->type = content_type_for(name);
  return true;
}

// Whether PATH starts with "/TOKEN/", compared in time independent of where they differ.
bool has_token(const std::string& path, const std::string& token) {
  if (path.size() < token.size() + 2) return false;
  unsigned diff = unsigned(path[0] != '/') | unsigned(path[token.size() + 1] != '/');
  for (size_t i = 0; i < token.size(); ++i) diff |= unsigned(static_cast<unsigned char>(path[i + 1]) ^ static_cast<unsigned char>(token[i]));
  return diff == 0;
}

// A socket bound to the loopback of FAMILY (AF_INET or AF_INET6) at PORT and listening; -1 with
// errno set when it cannot be.
int listen_loopback(int family, int port) {
  const int fd = ::socket(family, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));  // restarts within TIME_WAIT
  int r;
  if (family == AF_INET) {
    sockaddr_in addr = {};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(uint16_t(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    r = ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
  } else {
    ::setsockopt(fd, IPPROTO_IPV6, IPV6_V6ONLY, &one, sizeof(one));
    sockaddr_in6 addr = {};
    addr.sin6_family = AF_INET6;
    addr.sin6_port = htons(uint16_t(port));
    addr.sin6_addr = in6addr_loopback;
    r = ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
  }
  if (r != 0 || ::listen(fd, 128) != 0) {
    const int e = errno;
    ::close(fd);
    errno = e;
    return -1;
  }
  return fd;
}

int bound_port(int fd) {
  sockaddr_storage addr = {};
  socklen_t len = sizeof(addr);
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) return -1;
  if (addr.ss_family == AF_INET) return ntohs(reinterpret_cast<sockaddr_in*>(&addr)->sin_port);
  return ntohs(reinterpret_cast<sockaddr_in6*>(&addr)->sin6_port);
}

}  // namespace

std::string real_path(const std::string& path) {
  char* resolved = ::realpath(path.c_str(), nullptr);
  if (!resolved) return std::string();
  std::string out(resolved);
  std::free(resolved);
  return out;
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

struct HttpServer::State {
  std::vector<Route> routes;
  std::string token;
  bool verbose = false;

  std::mutex mutex;  // the slots' guarded fields
  Slot slots[kSlots];

  Response route(const std::string& method, const std::string& target) const;
  void handle(int slot, int fd);
  // Claims a slot for the new connection FD, closing the slowest connection when all are taken;
  // -1 when none can be had. Called by the accepting thread only.
  int claim(int fd);
  void release(int slot);
};

Response HttpServer::State::route(const std::string& method, const std::string& target) const {
  if (method != "GET" && method != "HEAD") return error_response(405);
  std::string raw = target;
  if (raw[0] != '/') {  // absolute form: http://host/path
    const size_t scheme = raw.find("://");
    if (scheme == std::string::npos) return error_response(400);
    const size_t slash = raw.find('/', scheme + 3);
    raw = slash == std::string::npos ? std::string("/") : raw.substr(slash);
  }
  raw = raw.substr(0, raw.find_first_of("?#"));
  std::string path;
  if (!percent_decode(raw, &path)) return error_response(400);

  if (!token.empty()) {
    if (path == "/" + token) {
      Response r = error_response(301);
      r.extra_headers = "Location: /" + token + "/\r\n";
      return r;
    }
    if (!has_token(path, token)) return error_response(403);
    path.erase(0, token.size() + 1);
  }

  for (const Route& r : routes) {
    if (r.kind == Route::kDirectory || r.path != path) continue;
    if (r.kind == Route::kMemory) {
      Response out;
      out.type = r.type;
      out.body = r.body;
      return out;
    }
    Response out;
    return file_response(open_beneath(r.dir->fd(), r.name), r.name, &out) ? out : error_response(404);
  }

  const Route* best = nullptr;
  for (const Route& r : routes)
    if (r.kind == Route::kDirectory && path.compare(0, r.path.size(), r.path) == 0 &&
        (!best || r.path.size() > best->path.size()))
      best = &r;
  if (!best) return error_response(404);
  const std::string rest = path.substr(best->path.size());
  if (!safe_relative_path(rest)) return error_response(404);
  Response out;
  return file_response(open_beneath(best->dir->fd(), rest), rest, &out) ? out : error_response(404);
}

int HttpServer::State::claim(int fd) {
  std::lock_guard<std::mutex> lock(mutex);
  const int64_t now = now_ms();
  int live = 0, free_slot = -1;
  for (int i = 0; i < kSlots; ++i) {
    const int phase = slots[i].phase.load();
    if (phase == kFree) {
      if (free_slot < 0) free_slot = i;
    } else if (!slots[i].closed) {
      ++live;
    }
  }
  if (free_slot < 0) return -1;
  if (live >= kMaxConnections) {
    // The slowest: draining, else the oldest without a whole head, else the slowest download.
    int victim = -1, victim_rank = 0;
    double victim_key = 0;
    for (int i = 0; i < kSlots; ++i) {
      Slot& s = slots[i];
      const int phase = s.phase.load();
      if (phase == kFree || s.closed) continue;
      int rank = 0;
      double key = 0;
      if (phase == kDraining) {
        rank = 3;
        key = double(-s.started);
      } else if (phase == kHead) {
        rank = 2;
        key = double(-s.started);
      } else {
        const int64_t elapsed = now - s.body_started.load();
        const double rate = double(s.sent.load()) * 1000.0 / double(std::max<int64_t>(elapsed, 1));
        if (elapsed < kSlowAfterMilliseconds || rate >= kSlowBytesPerSecond) continue;
        rank = 1;
        key = -rate;
      }
      if (rank > victim_rank || (rank == victim_rank && key > victim_key)) {
        victim = i;
        victim_rank = rank;
        victim_key = key;
      }
    }
    if (victim < 0) return -1;
    ::shutdown(slots[victim].fd, SHUT_RDWR);  // its thread sees the end and lets the slot go
    slots[victim].closed = true;
  }
  Slot& s = slots[free_slot];
  s.fd = fd;
  s.closed = false;
  s.started = now;
  s.sent.store(0);
  s.body_started.store(now);
  s.phase.store(kHead);
  return free_slot;
}

void HttpServer::State::release(int slot) {
  std::lock_guard<std::mutex> lock(mutex);
  slots[slot].fd = -1;
  slots[slot].closed = false;
  slots[slot].phase.store(kFree);
}

void HttpServer::State::handle(int slot, int fd) {
  Slot& me = slots[slot];
  set_send_timeout(fd, kRequestSeconds);
  std::string head;
  int64_t started;
  {
    std::lock_guard<std::mutex> lock(mutex);
    started = me.started;
  }
  const HeadResult got = read_head(fd, started + int64_t(kRequestSeconds) * 1000, &head);
  if (got == HeadResult::kGone) return;
  RequestHead request;
  Response r;
  if (got == HeadResult::kTooLarge) {
    r = error_response(431);
  } else if (const int status = parse_request_head(head, &request)) {
    r = error_response(status);
  } else if (request.has_host && !is_loopback_host(request.host)) {
    r = error_response(403);
  } else {
    r = route(request.method, request.target);
  }

  me.body_started.store(now_ms());
  me.phase.store(kBody);
  const uint64_t length = r.file >= 0 ? r.file_size : uint64_t(r.body.size());
  const std::string header = response_head(r, length);
  bool ok = send_all(fd, header.data(), header.size(), &me.sent);
  if (ok && request.method != "HEAD") {
    if (r.file < 0) {
      ok = send_all(fd, r.body.data(), r.body.size(), &me.sent);
    } else {
      std::vector<char> block(size_t(std::min<uint64_t>(kBlock, std::max<uint64_t>(length, 1))));
      for (uint64_t left = length; ok && left > 0;) {
        const ssize_t n = ::read(r.file, block.data(), size_t(std::min<uint64_t>(left, block.size())));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
          ok = false;  // the file shrank while being sent: end the connection short
          break;
        }
        ok = send_all(fd, block.data(), size_t(n), &me.sent);
        left -= uint64_t(n);
      }
    }
  }
  if (r.file >= 0) ::close(r.file);
  if (verbose)
    std::fprintf(stderr, "poselod: view: %s %s %d %llu%s\n", request.method.empty() ? "-" : printable(request.method).c_str(),
                 request.target.empty() ? "-" : printable(request.target).c_str(), r.status,
                 static_cast<unsigned long long>(length), ok ? "" : " (cut short)");
  if (ok) {
    me.phase.store(kDraining);
    drain(fd);
  }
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
  for (int fd : listen_fd_)
    if (fd >= 0) ::close(fd);
}

void HttpServer::set_verbose(bool verbose) { state_->verbose = verbose; }

void HttpServer::set_token(const std::string& token) { state_->token = token; }

void HttpServer::add_memory(const std::string& path, std::string body, std::string content_type) {
  Route r;
  r.kind = Route::kMemory;
  r.path = path;
  r.body = std::move(body);
  r.type = std::move(content_type);
  state_->routes.push_back(std::move(r));
}

bool HttpServer::add_file(const std::string& path, const std::string& file, std::string* error) {
  const std::string resolved = real_path(file);
  const size_t slash = resolved.rfind('/');
  if (resolved.empty() || slash == std::string::npos || slash + 1 == resolved.size()) {
    *error = file + ": " + std::strerror(ENOENT);
    return false;
  }
  Route r;
  r.kind = Route::kFile;
  r.path = path;
  r.name = resolved.substr(slash + 1);
  r.dir = std::make_shared<DirectoryHandle>();
  if (!r.dir->open(slash == 0 ? std::string("/") : resolved.substr(0, slash), error)) return false;
  state_->routes.push_back(std::move(r));
  return true;
}

bool HttpServer::add_directory(const std::string& prefix, const std::string& root, std::string* error) {
  Route r;
  r.kind = Route::kDirectory;
  r.path = prefix.empty() || prefix.back() != '/' ? prefix + "/" : prefix;
  r.dir = std::make_shared<DirectoryHandle>();
  if (!r.dir->open(root, error)) return false;
  state_->routes.push_back(std::move(r));
  return true;
}

bool HttpServer::listen(int port, std::string* error) {
  if (port < 0 || port > 65535) {
    *error = "port " + std::to_string(port) + " is out of range";
    return false;
  }
  // With port 0 the kernel picks a free IPv4 port; another program may hold that port on [::1],
  // so a few are tried.
  for (int attempt = 0; attempt < (port == 0 ? 16 : 1); ++attempt) {
    const int v4 = listen_loopback(AF_INET, port);
    if (v4 < 0) {
      *error = "cannot listen on 127.0.0.1:" + std::to_string(port) + ": " + std::strerror(errno);
      return false;
    }
    const int chosen = bound_port(v4);
    const int v6 = listen_loopback(AF_INET6, chosen);
    const int e6 = errno;
    if (v6 >= 0 || e6 == EAFNOSUPPORT || e6 == EADDRNOTAVAIL) {  // bound, or no IPv6 loopback here
      for (int& fd : listen_fd_)
        if (fd >= 0) ::close(fd);
      listen_fd_[0] = v4;
      listen_fd_[1] = v6;
      port_ = chosen;
      return true;
    }
    ::close(v4);
    if (port != 0) {
      *error = "cannot listen on [::1]:" + std::to_string(chosen) + ": " + std::strerror(e6) +
               " (another program answers for localhost on that port)";
      return false;
    }
  }
  *error = "cannot find a port free on both 127.0.0.1 and [::1]";
  return false;
}

bool HttpServer::serve(std::string* error) {
  if (listen_fd_[0] < 0) {
    *error = "the server is not listening";
    return false;
  }
  const std::shared_ptr<State> state = state_;
  pollfd listening[2] = {{listen_fd_[0], POLLIN, 0}, {listen_fd_[1], POLLIN, 0}};
  const nfds_t count = listen_fd_[1] >= 0 ? 2 : 1;
  for (;;) {
    const int ready = ::poll(listening, count, -1);
    if (ready < 0) {
      if (errno == EINTR) continue;
      *error = std::string("cannot wait for connections: ") + std::strerror(errno);
      return false;
    }
    for (nfds_t l = 0; l < count; ++l) {
      if (!(listening[l].revents & POLLIN)) continue;
      const int fd = ::accept4(listening[l].fd, nullptr, nullptr, SOCK_CLOEXEC);
      if (fd < 0) {
        const int e = errno;
        if (e == EINTR || e == EAGAIN || e == ECONNABORTED || e == EPROTO || e == EPERM || e == ENETDOWN ||
            e == EHOSTUNREACH)
          continue;
        if (e == EMFILE || e == ENFILE || e == ENOBUFS || e == ENOMEM) {  // wait for connections to end
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
          continue;
        }
        *error = std::string("cannot accept connections: ") + std::strerror(e);
        return false;
      }
      const int slot = state->claim(fd);
      if (slot < 0) {
        const Response r = error_response(503);
        const std::string reply = response_head(r, r.body.size()) + r.body;
        (void)::send(fd, reply.data(), reply.size(), MSG_NOSIGNAL | MSG_DONTWAIT);  // never blocks the acceptor
        ::close(fd);
        continue;
      }
      try {
        std::thread([state, slot, fd] {
          state->handle(slot, fd);
          state->release(slot);
          ::close(fd);
        }).detach();
      } catch (const std::system_error&) {  // no thread to be had: refuse this one
        state->release(slot);
        ::close(fd);
      }
    }
  }
}

}  // namespace poselod

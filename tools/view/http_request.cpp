// SPDX-License-Identifier: MIT
#include "http_request.h"

#include <cctype>
#include <cstring>

namespace poselod {

namespace {

// RFC 9110 tchar: the characters of a method or a header name.
bool is_token_char(unsigned char c) {
  return std::isalnum(c) || (c != 0 && std::strchr("!#$%&'*+-.^_`|~", c) != nullptr);
}

bool is_token(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!is_token_char(static_cast<unsigned char>(c))) return false;
  return true;
}

// "HTTP/" DIGIT "." DIGIT
bool is_version_syntax(const std::string& v) {
  return v.size() == 8 && v.compare(0, 5, "HTTP/") == 0 && std::isdigit(static_cast<unsigned char>(v[5])) &&
         v[6] == '.' && std::isdigit(static_cast<unsigned char>(v[7]));
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

int parse_request_head(const std::string& head, RequestHead* out) {
  *out = RequestHead();
  const size_t first_end = head.find("\r\n");
  const std::string line = head.substr(0, first_end);
  for (char c : line)
    if (static_cast<unsigned char>(c) <= 0x20 && c != ' ') return 400;  // controls, tabs, bare CR/LF
  const size_t a = line.find(' ');
  const size_t b = a == std::string::npos ? a : line.find(' ', a + 1);
  if (a == std::string::npos || b == std::string::npos || line.find(' ', b + 1) != std::string::npos) return 400;
  out->method = line.substr(0, a);
  out->target = line.substr(a + 1, b - a - 1);
  out->version = line.substr(b + 1);
  if (!is_token(out->method) || out->target.empty()) return 400;
  for (char c : out->target)
    if (static_cast<unsigned char>(c) == 0x7f) return 400;
  if (!is_version_syntax(out->version)) return 400;
  if (out->version != "HTTP/1.0" && out->version != "HTTP/1.1") return 505;

  int hosts = 0;
  for (size_t at = first_end; at != std::string::npos;) {
    const size_t start = at + 2, eol = head.find("\r\n", start);
    const std::string field = head.substr(start, eol == std::string::npos ? std::string::npos : eol - start);
    at = eol;
    for (char c : field)
      if ((static_cast<unsigned char>(c) < 0x20 && c != '\t') || c == 0x7f) return 400;
    const size_t colon = field.find(':');
    if (colon == std::string::npos) return 400;  // also a folded line: it starts with a space
    const std::string name = field.substr(0, colon);
    if (!is_token(name)) return 400;  // "Host :" has a space in its name
    if (lower(name) != "host") continue;
    if (++hosts > 1) return 400;
    const size_t vb = field.find_first_not_of(" \t", colon + 1), ve = field.find_last_not_of(" \t");
    out->host = vb == std::string::npos ? std::string() : lower(field.substr(vb, ve + 1 - vb));
    out->has_host = true;
  }
  if (!out->has_host && out->version == "HTTP/1.1") return 400;
  return 0;
}

bool is_loopback_host(const std::string& host) {
  std::string name = host;
  const size_t colon = host.empty() ? std::string::npos : host[0] == '[' ? host.find("]:") : host.rfind(':');
  if (colon != std::string::npos) {
    const size_t port_at = host[0] == '[' ? colon + 2 : colon + 1;
    const std::string port = host.substr(port_at);
    if (port.empty() || port.size() > 5) return false;
    for (char c : port)
      if (!std::isdigit(static_cast<unsigned char>(c))) return false;
    name = host.substr(0, host[0] == '[' ? colon + 1 : colon);
  }
  return name == "127.0.0.1" || name == "localhost" || name == "[::1]";
}

}  // namespace poselod

// SPDX-License-Identifier: MIT
#pragma once

// One HTTP/1.x request head, parsed strictly (RFC 9112), for the viewer's server.
//
// parse_request_head(HEAD, &out): HEAD is the request head without the blank line that ends it,
// lines ended by CRLF. Returns 0 when the head is acceptable (`out` filled), else the status to
// answer:
//   400  a request line that is not METHOD SP TARGET SP HTTP-VERSION (METHOD a token, TARGET
//        without controls or spaces); a header line that is not NAME ":" VALUE with NAME a token,
//        so "Host : x" (space before the colon) and folded continuation lines are refused; a
//        control byte other than tab in a header line (a bare CR or LF, a NUL); more than one
//        Host header; no Host header in an HTTP/1.1 request;
//   505  a well-formed version other than HTTP/1.0 and HTTP/1.1 (HTTP/1.9, HTTP/2.0).
// `host` is the Host header's value, trimmed and lower-cased; `has_host` tells whether there was
// one (HTTP/1.0 may leave it out).
//
// is_loopback_host(HOST): HOST (a lower-cased Host value) names this machine's loopback:
// 127.0.0.1, localhost or [::1], with an optional numeric port. A page elsewhere that rebinds its
// own DNS name to 127.0.0.1 sends that name, and is refused (DNS rebinding).
//
// Pure functions of their arguments; thread-safe.

#include <string>

namespace poselod {

struct RequestHead {
  std::string method, target, version, host;
  bool has_host = false;
};

int parse_request_head(const std::string& head, RequestHead* out);

bool is_loopback_host(const std::string& host);

}  // namespace poselod

// SPDX-License-Identifier: MIT
#include "view_command.h"

#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/command_line.h"
#include "http_server.h"

#ifndef POSELOD_VIEWER_SOURCE_DIR
#define POSELOD_VIEWER_SOURCE_DIR ""
#endif

namespace poselod {
namespace {

constexpr size_t kDefaultPort = 8765;

const char* kUsage =
    "usage: poselod view BAKED [options]\n"
    "\n"
    "Serves the browser viewer on http://127.0.0.1:PORT/ for a baked file until Ctrl-C. BAKED is a\n"
    ".glb/.gltf (one level or an MSFT_lod chain) or a .plod stream (which then needs --original).\n";
const char* kFooter =
    "Only the named files (and the buffers and images a glTF names in its folder) and the page\n"
    "are served, under a random token that the printed address carries.\n";

struct Role {
  std::string path, name, kind;  // kind: glb, gltf or plod
};

int failure(const std::string& message) {
  std::fprintf(stderr, "poselod: error: %s\n", message.c_str());
  return 1;
}

std::string base_name(const std::string& path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string folder_of(const std::string& path) {
  const size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? std::string("/") : path.substr(0, slash);
}

bool is_file(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

bool is_dir(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

// Empty when `path` is a readable regular file, else the problem.
std::string file_problem(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return std::strerror(errno);
  if (!S_ISREG(st.st_mode)) return "not a regular file";
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) return std::string("cannot read it: ") + std::strerror(errno);
  ::close(fd);
  return std::string();
}

std::string executable_folder() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return std::string();
  return folder_of(std::string(buf, size_t(n)));
}

nlohmann::json role_json(const Role& r, const char* role) {
  if (r.path.empty()) return nullptr;
  return {{"url", std::string("files/") + role + "/" + percent_encode(r.name)}, {"name", r.name}, {"kind", r.kind}};
}

// 128 random bits as 32 hex digits, for the address's token; empty when the system has none.
std::string random_token() {
  unsigned char bytes[16];
  size_t got = 0;
  while (got < sizeof(bytes)) {
    const ssize_t n = ::getrandom(bytes + got, sizeof(bytes) - got, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return std::string();
    got += size_t(n);
  }
  static const char* kHex = "0123456789abcdef";
  std::string token;
  for (unsigned char b : bytes) {
    token += kHex[b >> 4];
    token += kHex[b & 15];
  }
  return token;
}

// The glTF JSON of a .gltf, or of a .glb's JSON chunk; null when it cannot be read (the page then
// reports the file's problem itself).
nlohmann::json gltf_json(const Role& r) {
  constexpr uint64_t kMaxJson = 256ull << 20;
  std::ifstream in(r.path, std::ios::binary);
  std::string text;
  if (r.kind == "glb") {
    unsigned char header[20];
    if (!in.read(reinterpret_cast<char*>(header), sizeof(header)) || std::memcmp(header, "glTF", 4) != 0 ||
        std::memcmp(header + 16, "JSON", 4) != 0)
      return nullptr;
    const uint64_t length = uint64_t(header[12]) | uint64_t(header[13]) << 8 | uint64_t(header[14]) << 16 |
                            uint64_t(header[15]) << 24;
    if (length > kMaxJson) return nullptr;
    text.resize(size_t(length));
    if (!in.read(&text[0], std::streamsize(length))) return nullptr;
  } else {
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (text.size() > kMaxJson) return nullptr;
  }
  return nlohmann::json::parse(text, nullptr, false);
}

// A glTF URI as the relative path the browser asks for ("a/./b%20c.png" -> "a/b c.png"); empty
// when it is no plain relative path (a data: URI, another scheme, absolute, "..").
std::string relative_uri(const std::string& uri) {
  const size_t colon = uri.find(':'), slash = uri.find('/');
  if (uri.empty() || uri[0] == '/' || (colon != std::string::npos && (slash == std::string::npos || colon < slash)))
    return std::string();
  std::string decoded;
  if (!percent_decode(uri.substr(0, uri.find_first_of("?#")), &decoded)) return std::string();
  std::string out;
  size_t start = 0;
  for (;;) {
    const size_t end = decoded.find('/', start);
    const std::string part = decoded.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (part == ".." || part.find('\\') != std::string::npos || part.find('\0') != std::string::npos) return std::string();
    if (!part.empty() && part != ".") out += (out.empty() ? "" : "/") + part;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

// The relative buffer and image URIs of the role's glTF that resolve to files inside its folder.
std::vector<std::string> referenced_files(const Role& r) {
  std::vector<std::string> out;
  if (r.kind != "glb" && r.kind != "gltf") return out;
  const nlohmann::json doc = gltf_json(r);
  if (!doc.is_object()) return out;
  const std::string folder = real_path(folder_of(r.path));
  for (const char* list : {"buffers", "images"}) {
    const auto it = doc.find(list);
    if (it == doc.end() || !it->is_array()) continue;
    for (const nlohmann::json& item : *it) {
      if (!item.is_object() || !item.contains("uri") || !item["uri"].is_string()) continue;
      const std::string rel = relative_uri(item["uri"].get<std::string>());
      if (rel.empty() || folder.empty()) continue;
      const std::string resolved = real_path(folder + "/" + rel);
      if (resolved.size() <= folder.size() + 1 || resolved.compare(0, folder.size() + 1, folder + "/") != 0) continue;
      if (!is_file(resolved) || std::find(out.begin(), out.end(), rel) != out.end()) continue;
      out.push_back(rel);
    }
  }
  return out;
}

struct ViewOptions {
  std::string viewer_dir;
  std::vector<std::string> positional;
  Role baked, original, stream;
  size_t port = kDefaultPort;
  bool verbose = false;
};

void declare_view_options(CommandLine* cli, ViewOptions* o) {
  cli->positionals(&o->positional);
  cli->value("--original", &o->original.path, "IN.glb", "the file that was baked, shown side by side (.glb or .gltf)",
             text("needs a .glb or .gltf file"));
  cli->value("--stream", &o->stream.path, "S.plod", "the progressive stream, refined in the page", text("needs a .plod file"));
  cli->value("--port", &o->port, "N", "port on 127.0.0.1, 0 = any free port", integer(0, 65535, "needs a number from 0 to 65535"));
  cli->value("--viewer-dir", &o->viewer_dir, "DIR", "the viewer page (index.html, node_modules/three)",
             text("needs a folder", false))
      ->default_str("$POSELOD_VIEWER_DIR, then <bin>/../share/poselod/viewer, then the source tree's tools/viewer");
  cli->flag("-v,--verbose", &o->verbose, "one line per request on stderr");
}

// The baked file's role from its extension, then every role's kind and name; 0, or the exit code
// of the usage error or the unreadable file.
int resolve_roles(const CommandLine& cli, ViewOptions* o) {
  Role &baked = o->baked, &original = o->original, &stream = o->stream;
  const std::string first = o->positional[0], first_ext = extension_of(first);
  if (first_ext == "plod") {
    if (!stream.path.empty()) return cli.usage_error(first + " is a stream already: --stream is not needed");
    if (original.path.empty())
      return cli.usage_error("a .plod stream needs --original IN.glb (it carries no node hierarchy or animation)");
    stream.path = first;
  } else if (first_ext == "glb" || first_ext == "gltf") {
    baked.path = first;
  } else {
    return cli.usage_error(first + ": not a .glb, .gltf or .plod file");
  }
  for (Role* r : {&baked, &original, &stream}) {
    if (r->path.empty()) continue;
    r->kind = extension_of(r->path);
    r->name = base_name(r->path);
  }
  if (!original.path.empty() && original.kind != "glb" && original.kind != "gltf")
    return cli.usage_error("--original " + original.path + ": not a .glb or .gltf file");
  if (!stream.path.empty() && stream.kind != "plod")
    return cli.usage_error("--stream " + stream.path + ": not a .plod file");
  for (const Role* r : {&baked, &original, &stream}) {
    if (r->path.empty()) continue;
    const std::string problem = file_problem(r->path);
    if (!problem.empty()) return failure(r->path + ": " + problem);
  }
  return 0;
}

// The viewer page: --viewer-dir, else $POSELOD_VIEWER_DIR, the installed page, the source tree's.
// Empty, with the message in `error`, when none has an index.html and three.js.
std::string find_viewer_page(const std::string& viewer_dir, std::string* error) {
  std::vector<std::string> candidates;
  if (!viewer_dir.empty()) {
    candidates.push_back(viewer_dir);
  } else {
    if (const char* env = std::getenv("POSELOD_VIEWER_DIR"))
      if (*env) candidates.push_back(env);
    const std::string exe = executable_folder();
    if (!exe.empty()) candidates.push_back(exe + "/../share/poselod/viewer");
    if (*POSELOD_VIEWER_SOURCE_DIR) candidates.push_back(POSELOD_VIEWER_SOURCE_DIR);
  }
  std::string page;
  for (const std::string& c : candidates)
    if (is_file(c + "/index.html")) {
      page = real_path(c);
      break;
    }
  if (page.empty()) {
    std::string looked;
    for (const std::string& c : candidates) looked += (looked.empty() ? "" : ", ") + c;
    *error = "no viewer page found (no index.html in " + looked + "; give its folder with --viewer-dir)";
    return std::string();
  }
  if (!is_file(page + "/node_modules/three/build/three.module.js") || !is_file(page + "/node_modules/fzstd/esm/index.mjs")) {
    *error = "the viewer page needs three.js and fzstd: run  npm ci --prefix " + page;
    return std::string();
  }
  return page;
}

// The page's own files: the page, its style and scripts, three.js's modules and fzstd's (the
// stream's zstd decoder); its config.
bool add_page_files(const std::string& page, const ViewOptions& o, HttpServer* server, std::string* error) {
  const nlohmann::json config = {{"baked", role_json(o.baked, "baked")},
                                 {"original", role_json(o.original, "original")},
                                 {"stream", role_json(o.stream, "stream")}};
  if (!server->add_file("/", page + "/index.html", error) || !server->add_file("/index.html", page + "/index.html", error) ||
      !server->add_directory("/node_modules/three/build/", page + "/node_modules/three/build", error) ||
      !server->add_file("/node_modules/fzstd/esm/index.mjs", page + "/node_modules/fzstd/esm/index.mjs", error))
    return false;
  if (is_file(page + "/viewer.css") && !server->add_file("/viewer.css", page + "/viewer.css", error)) return false;
  for (const char* folder : {"/src/", "/node_modules/three/examples/jsm/"})
    if (is_dir(page + folder) && !server->add_directory(folder, page + folder, error)) return false;
  server->add_memory("/config.json", config.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n",
                     "application/json");
  return true;
}

// The named files, and the buffers and images their glTF refers to.
bool add_role_files(const ViewOptions& o, HttpServer* server, std::string* error) {
  const std::pair<const Role*, const char*> roles[] = {{&o.baked, "baked"}, {&o.original, "original"}, {&o.stream, "stream"}};
  for (const auto& [r, role] : roles) {
    if (r->path.empty()) continue;
    const std::string prefix = std::string("/files/") + role + "/";
    if (!server->add_file(prefix + r->name, r->path, error)) return false;
    for (const std::string& rel : referenced_files(*r))
      if (rel != r->name && !server->add_file(prefix + rel, folder_of(r->path) + "/" + rel, error)) return false;
  }
  return true;
}

int run_view(const ViewOptions& o) {
  std::string error;
  const std::string page = find_viewer_page(o.viewer_dir, &error);
  if (page.empty()) return failure(error);
  const std::string token = random_token();
  if (token.empty()) return failure(std::string("no random numbers for the address's token: ") + std::strerror(errno));
  HttpServer server;
  server.set_verbose(o.verbose);
  server.set_token(token);
  if (!add_page_files(page, o, &server, &error) || !add_role_files(o, &server, &error)) return failure(error);

  if (!server.listen(int(o.port), &error))
    return failure(error + " (choose another port with --port, or --port 0 for any free one)");
  std::printf("poselod: viewer at http://127.0.0.1:%d/%s/ (Ctrl-C to stop)\n", server.port(), token.c_str());
  std::fflush(stdout);
  if (!server.serve(&error)) return failure(error);
  return 0;
}

}  // namespace

int view_main(const std::vector<std::string>& args) {
  ViewOptions o;
  CommandLine cli("view", kUsage, kFooter);
  declare_view_options(&cli, &o);
  const int parsed = cli.parse(args);
  if (parsed != 0) return parsed == kHelpShown ? 0 : parsed;
  if (o.positional.empty()) return cli.usage_error("view needs a baked .glb, .gltf or .plod file");
  if (o.positional.size() > 1) return cli.usage_error("view takes one baked file (see --original, --stream)");
  if (const int status = resolve_roles(cli, &o); status != 0) return status;
  return run_view(o);
}

}  // namespace poselod

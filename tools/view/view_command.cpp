// SPDX-License-Identifier: MIT
#include "view_command.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bake/cli_args.h"
#include "http_server.h"

#ifndef POSELOD_VIEWER_SOURCE_DIR
#define POSELOD_VIEWER_SOURCE_DIR ""
#endif

namespace poselod {
namespace {

constexpr size_t kDefaultPort = 8765;

const char* kHelp =
    "usage: poselod view BAKED [options]\n"
    "\n"
    "Serves the browser viewer on http://127.0.0.1:PORT/ for a baked file until Ctrl-C. BAKED is a\n"
    ".glb/.gltf (one level or an MSFT_lod chain) or a .plod stream (which then needs --original).\n"
    "\n"
    "  --original IN.glb      the file that was baked, shown side by side (.glb or .gltf)\n"
    "  --stream S.plod        the progressive stream, refined in the page\n"
    "  --port N               port on 127.0.0.1, 0 = any free port            [8765]\n"
    "  --viewer-dir DIR       the viewer page (index.html, node_modules/three)\n"
    "                         [$POSELOD_VIEWER_DIR, then <bin>/../share/poselod/viewer, then the\n"
    "                          source tree's tools/viewer]\n"
    "  --verbose              one line per request on stderr\n";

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
  return {{"url", std::string("/files/") + role + "/" + percent_encode(r.name)}, {"name", r.name}, {"kind", r.kind}};
}

}  // namespace

int view_main(ArgReader& args) {
  std::string arg, v, viewer_dir;
  std::vector<std::string> positional;
  Role baked, original, stream;
  size_t port = kDefaultPort;
  bool verbose = false;
  while (args.next(&arg)) {
    if (arg == "--help" || arg == "-h") {
      std::fputs(kHelp, stdout);
      return 0;
    } else if (arg == "--original") {
      if (!args.value(&original.path)) return usage_error("view", "--original needs a .glb or .gltf file");
    } else if (arg == "--stream") {
      if (!args.value(&stream.path)) return usage_error("view", "--stream needs a .plod file");
    } else if (arg == "--port") {
      if (!args.value(&v) || !parse_size(v, &port) || port > 65535)
        return usage_error("view", "--port needs a number from 0 to 65535");
    } else if (arg == "--viewer-dir") {
      if (!args.value(&viewer_dir) || viewer_dir.empty()) return usage_error("view", "--viewer-dir needs a folder");
    } else if (arg == "--verbose" || arg == "-v") {
      verbose = true;
    } else if (arg.rfind("-", 0) == 0 && arg.size() > 1) {
      return usage_error("view", "unknown option '" + arg + "'");
    } else {
      positional.push_back(arg);
    }
  }
  if (positional.empty()) return usage_error("view", "view needs a baked .glb, .gltf or .plod file");
  if (positional.size() > 1) return usage_error("view", "view takes one baked file (see --original, --stream)");

  const std::string first = positional[0], first_ext = extension_of(first);
  if (first_ext == "plod") {
    if (!stream.path.empty()) return usage_error("view", first + " is a stream already: --stream is not needed");
    if (original.path.empty())
      return usage_error("view", "a .plod stream needs --original IN.glb (it carries no node hierarchy or animation)");
    stream.path = first;
  } else if (first_ext == "glb" || first_ext == "gltf") {
    baked.path = first;
  } else {
    return usage_error("view", first + ": not a .glb, .gltf or .plod file");
  }
  for (Role* r : {&baked, &original, &stream}) {
    if (r->path.empty()) continue;
    r->kind = extension_of(r->path);
    r->name = base_name(r->path);
  }
  if (!original.path.empty() && original.kind != "glb" && original.kind != "gltf")
    return usage_error("view", "--original " + original.path + ": not a .glb or .gltf file");
  if (!stream.path.empty() && stream.kind != "plod")
    return usage_error("view", "--stream " + stream.path + ": not a .plod file");
  for (const Role* r : {&baked, &original, &stream}) {
    if (r->path.empty()) continue;
    const std::string problem = file_problem(r->path);
    if (!problem.empty()) return failure(r->path + ": " + problem);
  }

  // The viewer page.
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
    return failure("no viewer page found (no index.html in " + looked + "; give its folder with --viewer-dir)");
  }
  if (!is_file(page + "/node_modules/three/build/three.module.js"))
    return failure("the viewer page needs three.js: run  npm ci --prefix " + page);

  const nlohmann::json config = {
      {"baked", role_json(baked, "baked")}, {"original", role_json(original, "original")}, {"stream", role_json(stream, "stream")}};

  HttpServer server;
  server.set_verbose(verbose);
  std::string error;
  server.add_file("/", page + "/index.html");
  server.add_file("/index.html", page + "/index.html");
  server.add_memory("/config.json", config.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n",
                    "application/json");
  const std::pair<const Role*, const char*> roles[] = {{&baked, "baked"}, {&original, "original"}, {&stream, "stream"}};
  for (const auto& [r, role] : roles) {
    if (r->path.empty()) continue;
    const std::string prefix = std::string("/files/") + role + "/";
    // The file itself by its exact name (even one a directory route would refuse, such as a
    // hidden name), and its folder for the files it refers to.
    server.add_file(prefix + r->name, real_path(r->path));
    if (!server.add_directory(prefix, folder_of(r->path), &error)) return failure(error);
  }
  if (!server.add_directory("/", page, &error)) return failure(error);

  if (!server.listen(int(port), &error))
    return failure(error + " (choose another port with --port, or --port 0 for any free one)");
  std::printf("poselod: viewer at http://127.0.0.1:%d/ (Ctrl-C to stop)\n", server.port());
  std::fflush(stdout);
  if (!server.serve(&error)) return failure(error);
  return 0;
}

}  // namespace poselod

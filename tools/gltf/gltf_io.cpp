// SPDX-License-Identifier: MIT
#include "gltf_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include <nlohmann/json.hpp>

namespace poselod {
namespace {

struct FsContext {
  std::string root;  // canonical folder of the input file, with a trailing '/'
  std::string refused;
};

std::string canonical(const std::string& path) {
  char buf[PATH_MAX];
  if (!realpath(path.c_str(), buf)) return std::string();
  return std::string(buf);
}

bool inside_root(const FsContext& ctx, const std::string& path) {
  const std::string c = canonical(path);
  return !c.empty() && c.compare(0, ctx.root.size(), ctx.root) == 0;
}

bool fs_file_exists(const std::string& path, void* user) {
  auto* ctx = static_cast<FsContext*>(user);
  if (!inside_root(*ctx, path)) {
    if (tinygltf::FileExists(path, nullptr)) ctx->refused = path;
    return false;
  }
  return tinygltf::FileExists(path, nullptr);
}

std::string fs_expand(const std::string& path, void*) { return path; }  // no ~ or $VAR expansion

bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  auto* ctx = static_cast<FsContext*>(user);
  if (!inside_root(*ctx, path)) {
    ctx->refused = path;
    if (err) *err += "refusing to read '" + path + "': it is outside the input file's folder\n";
    return false;
  }
  return tinygltf::ReadWholeFile(out, err, path, nullptr);
}

bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing side files is not supported\n";
  return false;
}

// Keeps the encoded image bytes as they are (URI and data-URI images). An image in a buffer view
// stays there: its bytes are not touched, because tinygltf passes a pointer computed from the
// view's offset and length without checking them against the buffer (a view whose offset + length
// wraps around points outside it); the exporter checks every view it copies.
bool keep_image_bytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void*) {
  image->width = image->height = image->component = image->bits = image->pixel_type = -1;
  image->as_is = true;
  if (image->bufferView >= 0) return true;
  image->image.assign(bytes, bytes + size);
  return true;
}

// Leaves images untouched on write (they are embedded by the exporter as buffer views).
bool no_image_write(const std::string*, const std::string*, const tinygltf::Image*, bool, std::string*, void*) {
  return false;
}

bool ends_with(const std::string& s, const char* suffix) {
  const size_t n = std::strlen(suffix);
  if (s.size() < n) return false;
  for (size_t i = 0; i < n; ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - n + i])) != suffix[i]) return false;
  return true;
}

std::string first_line(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  const size_t nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

// A little-endian 32-bit field of a .glb header.
uint32_t u32_at(const unsigned char* p, size_t at) {
  uint32_t v = 0;
  std::memcpy(&v, p + at, 4);
  return v;
}

// Deepest nesting of arrays and objects in a JSON text (strings skipped), stopping once past
// `limit`. tinygltf converts "extras" and extensions recursively, so a deeply nested document
// would overflow the stack: such files are refused before parsing.
size_t json_depth(const unsigned char* p, size_t n, size_t limit) {
  size_t depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (size_t i = 0; i < n && deepest <= limit; ++i) {
    const unsigned char c = p[i];
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

constexpr size_t kMaxJsonDepth = 256;

// One tinygltf load from bytes (.glb when they start with "glTF", else JSON) with the project's
// callbacks (external files only inside ctx.root, images kept encoded) and the checks every
// loaded file gets.
bool load_bytes(const unsigned char* data, size_t size, const std::string& name, FsContext& ctx,
                const std::string& base_dir, tinygltf::Model* out, std::string* error, std::vector<std::string>* warnings) {
  if (size > 0xffffffffu) {
    *error = name + ": not a readable glTF file: larger than 4 GB";
    return false;
  }
  const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const unsigned char* json = data;
  size_t json_size = size;
  if (binary) {
    if (size >= 8 && u32_at(data, 4) != 2) {
      *error = name + ": not a readable glTF file: binary glTF version " + std::to_string(u32_at(data, 4)) +
               " (only version 2 is supported)";
      return false;
    }
    // The JSON chunk, as far as the header says and the bytes go (tinygltf reports bad framing).
    json = data + std::min<size_t>(size, 20);
    json_size = size >= 20 ? std::min<size_t>(u32_at(data, 12), size - 20) : 0;
  }
  if (json_depth(json, json_size, kMaxJsonDepth) > kMaxJsonDepth) {
    *error = name + ": not a readable glTF file: its JSON is nested more than " + std::to_string(kMaxJsonDepth) +
             " levels deep";
    return false;
  }
  tinygltf::TinyGLTF loader;
  tinygltf::FsCallbacks fs{&fs_file_exists, &fs_expand, &fs_read, &fs_write, &ctx};
  loader.SetFsCallbacks(fs);
  loader.SetImageLoader(&keep_image_bytes, nullptr);
  std::string err, warn;
  tinygltf::Model model;
  const bool ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, data, unsigned(size), base_dir)
                         : loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(data),
                                                      unsigned(size), base_dir);
  if (!ctx.refused.empty()) {
    *error = name + ": refers to '" + ctx.refused + "', which is outside the input file's folder";
    return false;
  }
  if (!ok) {
    *error = name + ": not a readable glTF file: " + (err.empty() ? std::string("unknown error") : first_line(err));
    return false;
  }
  if (warnings && !warn.empty()) {
    std::istringstream lines(warn);
    for (std::string line; std::getline(lines, line);)
      if (!line.empty()) warnings->push_back(line);
  }
  for (const std::vector<std::string>* list : {&model.extensionsRequired, &model.extensionsUsed}) {
    for (const std::string& ext : *list) {
      if (ext == "KHR_draco_mesh_compression" || ext == "EXT_meshopt_compression" || ext == "KHR_meshopt_compression") {
        *error = name + ": uses " + ext + ", compressed geometry this tool cannot simplify (decompress it first, e.g. "
                                          "with gltf-transform or gltfpack without compression)";
        return false;
      }
    }
  }
  *out = std::move(model);
  return true;
}

}  // namespace

bool load_gltf(const std::string& path, tinygltf::Model* out, std::string* error, std::vector<std::string>* warnings) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open file (" + std::strerror(errno) + ")";
    return false;
  }
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) {
    *error = path + ": cannot read file (" + std::strerror(errno) + ")";
    return false;
  }
  FsContext ctx;
  const std::string file = canonical(path);
  const size_t slash = file.rfind('/');
  ctx.root = slash == std::string::npos ? std::string("/") : file.substr(0, slash + 1);
  return load_bytes(bytes.data(), bytes.size(), path, ctx, ctx.root, out, error, warnings);
}

bool load_gltf_memory(const unsigned char* data, size_t size, const std::string& name, tinygltf::Model* out,
                      std::string* error, std::vector<std::string>* warnings) {
  FsContext ctx;  // no folder: every external resource is refused
  ctx.root = std::string(1, '\0');
  return load_bytes(data, size, name, ctx, "", out, error, warnings);
}

namespace {

// Temporary files of outputs being written or staged, for the signal handler to remove. Fixed
// storage and plain flags: the handler may only use async-signal-safe calls (unlink).
constexpr int kMaxPending = 64;
char g_pending[kMaxPending][PATH_MAX];
volatile sig_atomic_t g_pending_used[kMaxPending];

void remember_temporary(const char* name) {
  if (std::strlen(name) >= PATH_MAX) return;
  for (int i = 0; i < kMaxPending; ++i)
    if (!g_pending_used[i]) {
      std::strcpy(g_pending[i], name);
      g_pending_used[i] = 1;
      return;
    }
}

void forget_temporary(const char* name) {
  for (int i = 0; i < kMaxPending; ++i)
    if (g_pending_used[i] && std::strcmp(g_pending[i], name) == 0) g_pending_used[i] = 0;
}

extern "C" void remove_temporaries_and_reraise(int sig) {
  for (int i = 0; i < kMaxPending; ++i)
    if (g_pending_used[i]) ::unlink(g_pending[i]);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

// Writes `bytes` to a new flushed temporary file next to `path`; its name in `out_temp`.
bool write_temporary(const std::string& path, const char* data, size_t size, std::string* out_temp, std::string* error) {
  const size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? std::string(".") : path.substr(0, slash);
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  std::string tmpl = dir + "/." + base + ".tmp-XXXXXX";
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  const int fd = mkstemp(name.data());
  if (fd < 0) {
    *error = path + ": cannot create a temporary file in '" + dir + "' (" + std::strerror(errno) + ")";
    return false;
  }
  remember_temporary(name.data());
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd, data + done, size - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      *error = path + ": write failed (" + std::strerror(errno) + ")";
      ::close(fd);
      ::unlink(name.data());
      forget_temporary(name.data());
      return false;
    }
    done += size_t(n);
  }
  if (::fsync(fd) != 0 || ::fchmod(fd, 0644) != 0) {
    *error = path + ": cannot flush the output (" + std::strerror(errno) + ")";
    ::close(fd);
    ::unlink(name.data());
    forget_temporary(name.data());
    return false;
  }
  ::close(fd);
  *out_temp = name.data();
  return true;
}

}  // namespace

bool write_file_atomic(const std::string& path, const std::string& bytes, std::string* error) {
  StagedFiles files;
  return files.stage(path, bytes, error) && files.commit(error);
}

void remove_temporaries_on_signals() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction action = {};
    action.sa_handler = &remove_temporaries_and_reraise;
    sigemptyset(&action.sa_mask);
    ::sigaction(sig, &action, nullptr);
  }
}

StagedFiles::~StagedFiles() {
  for (const auto& f : staged_) {
    ::unlink(f.first.c_str());
    forget_temporary(f.first.c_str());
  }
}

bool StagedFiles::stage(const std::string& path, const std::string& bytes, std::string* error) {
  return stage(path, bytes.data(), bytes.size(), error);
}

bool StagedFiles::stage(const std::string& path, const void* data, size_t size, std::string* error) {
  std::string temp;
  if (!write_temporary(path, static_cast<const char*>(data), size, &temp, error)) return false;
  staged_.push_back({temp, path});
  return true;
}

bool StagedFiles::commit(std::string* error) {
  while (!staged_.empty()) {
    const auto& f = staged_.front();
    if (std::rename(f.first.c_str(), f.second.c_str()) != 0) {
      *error = f.second + ": cannot rename the temporary file into place (" + std::strerror(errno) + ")";
      return false;  // the rest are removed by the destructor
    }
    forget_temporary(f.first.c_str());
    staged_.erase(staged_.begin());
  }
  return true;
}

namespace {

// tinygltf writes an object that has no property it knows (a node or a scene written as {}, which
// glTF allows) as null, which no reader accepts, tinygltf included. Puts {} back in the top-level
// arrays; false when there was nothing to mend (the text is then left as it was).
bool mend_null_objects(std::string* json_text, int indent) {
  if (json_text->find("null") == std::string::npos) return false;
  nlohmann::json doc = nlohmann::json::parse(*json_text, nullptr, false);
  if (!doc.is_object()) return false;
  bool mended = false;
  for (auto& item : doc.items()) {
    if (!item.value().is_array()) continue;
    for (nlohmann::json& element : item.value())
      if (element.is_null()) {
        element = nlohmann::json::object();
        mended = true;
      }
  }
  if (mended) *json_text = doc.dump(indent);
  return mended;
}

const unsigned char* bytes_of(const std::string& s) { return reinterpret_cast<const unsigned char*>(s.data()); }

void append_u32(std::string* s, uint32_t v) { s->append(reinterpret_cast<const char*>(&v), 4); }

}  // namespace

bool serialize_gltf(const tinygltf::Model& model, const std::string& path, std::string* out, std::string* error) {
  tinygltf::TinyGLTF writer;
  writer.SetImageWriter(&no_image_write, nullptr);
  const bool json = ends_with(path, ".gltf");
  std::ostringstream stream;
  if (!writer.WriteGltfSceneToStream(&model, stream, json, !json)) {
    *error = path + ": cannot serialize the glTF";
    return false;
  }
  *out = stream.str();
  if (json) {
    mend_null_objects(out, 2);
  } else if (out->size() >= 20 && out->compare(16, 4, "JSON") == 0 && u32_at(bytes_of(*out), 12) <= out->size() - 20) {
    // .glb: mend the JSON chunk, then frame it again (padded with spaces to 4 bytes).
    const uint32_t json_size = u32_at(bytes_of(*out), 12);
    std::string text = out->substr(20, json_size);
    if (mend_null_objects(&text, -1)) {
      while (text.size() % 4) text += ' ';
      const std::string rest = out->substr(20 + json_size);
      std::string glb = out->substr(0, 8);
      append_u32(&glb, uint32_t(12 + 8 + text.size() + rest.size()));
      append_u32(&glb, uint32_t(text.size()));
      glb += "JSON";
      glb += text;
      glb += rest;
      *out = std::move(glb);
    }
  }
  return true;
}

bool save_gltf(const tinygltf::Model& model, const std::string& path, std::string* error) {
  std::string bytes;
  return serialize_gltf(model, path, &bytes, error) && write_file_atomic(path, bytes, error);
}

}  // namespace poselod

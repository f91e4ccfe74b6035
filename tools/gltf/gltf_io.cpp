// SPDX-License-Identifier: MIT
#include "gltf_io.h"

#include "gltf_compress.h"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include <nlohmann/json.hpp>

#include "gltf_compress.h"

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

// Extensions a file may list in extensionsRequired, with why each is safe (docs/gltf_input.md).
// An entry ending in '_' is a prefix.
const char* const kSupportedRequired[] = {
    "KHR_mesh_quantization",    // accessors are read by component type, normalized or not
    "EXT_mesh_gpu_instancing",  // instance attributes are carried over; the export remaps their accessors
    "KHR_materials_",           // materials (and KHR_materials_variants' mappings) are copied unchanged
    "KHR_texture_transform",    // texture coordinates are carried as they are, the transform stays on the material
    "KHR_texture_basisu",       // images and textures: their bytes are copied unchanged
    "EXT_texture_webp",
    "EXT_texture_avif",
    "MSFT_texture_dds",
    "KHR_lights_punctual",      // lights, cameras and metadata: copied unchanged
    "EXT_lights_image_based",
    "KHR_xmp",
    "KHR_xmp_json_ld",
    "MSFT_lod",                 // other levels are meshes outside the default scene, copied unchanged
};

// Geometry compression: the accessors' data is not where the core spec says, so poselod cannot
// read it, and a kept extension would describe data that no longer matches the simplified mesh.
struct Compression {
  const char* name;
  const char* what;
  const char* decompress;
};
const Compression kCompression[] = {
    {"KHR_draco_mesh_compression", "Draco-compressed geometry", "with glTF-Transform: gltf-transform cp IN OUT"},
    {"EXT_meshopt_compression", "meshopt-compressed buffers", "with gltfpack -i IN -o OUT -noq, or glTF-Transform"},
    {"KHR_meshopt_compression", "meshopt-compressed buffers", "with gltfpack -i IN -o OUT -noq, or glTF-Transform"},
};

bool contains(const std::vector<std::string>& list, const std::string& s) {
  return std::find(list.begin(), list.end(), s) != list.end();
}

// "MAJOR.MINOR" (the pattern glTF gives asset.version and asset.minVersion), each at most 9 digits.
bool parse_version(const std::string& s, unsigned* major, unsigned* minor) {
  const size_t dot = s.find('.');
  if (dot == std::string::npos || dot == 0 || dot > 9) return false;
  const size_t minor_digits = s.size() - dot - 1;
  if (minor_digits == 0 || minor_digits > 9) return false;
  for (size_t i = 0; i < s.size(); ++i)
    if (i != dot && !(s[i] >= '0' && s[i] <= '9')) return false;
  *major = unsigned(std::stoul(s.substr(0, dot)));
  *minor = unsigned(std::stoul(s.substr(dot + 1)));
  return true;
}

// An array of extension names (absent: empty).
bool read_names(const nlohmann::json& doc, const char* key, std::vector<std::string>* out, std::string* problem) {
  const auto it = doc.find(key);
  if (it == doc.end()) return true;
  bool ok = it->is_array();
  if (ok)
    for (const nlohmann::json& e : *it) {
      if (!e.is_string()) {
        ok = false;
        break;
      }
      out->push_back(e.get<std::string>());
    }
  if (!ok) *problem = std::string(key) + " is not an array of extension names (invalid glTF)";
  return ok;
}

// Each element of the top-level array `key` must be an object whose array `member` has at least
// one element (glTF's minItems 1 for mesh primitives, animation channels and samplers, skin joints).
bool check_non_empty(const nlohmann::json& doc, const char* key, const char* what, const char* member,
                     std::string* problem) {
  const auto list = doc.find(key);
  if (list == doc.end()) return true;
  if (!list->is_array()) {
    *problem = std::string(key) + " is not an array (invalid glTF)";
    return false;
  }
  for (size_t i = 0; i < list->size(); ++i) {
    const nlohmann::json& e = (*list)[i];
    const std::string label = std::string(what) + " " + std::to_string(i);
    if (!e.is_object()) {
      *problem = label + " is not an object (invalid glTF)";
      return false;
    }
    const auto m = e.find(member);
    if (m == e.end() || !m->is_array() || m->empty()) {
      const auto name = e.find("name");
      const std::string named =
          name != e.end() && name->is_string() ? " '" + printable_text(name->get<std::string>(), 80) + "'" : "";
      *problem = label + named + " has no " + member + " (glTF requires at least one)";
      return false;
    }
  }
  return true;
}

// Every primitive is an object with an "attributes" object (tinygltf drops one without, silently).
// Runs after check_non_empty has seen that every mesh has a primitives array.
bool check_primitives(const nlohmann::json& doc, std::string* problem) {
  const auto meshes = doc.find("meshes");
  if (meshes == doc.end()) return true;
  for (size_t m = 0; m < meshes->size(); ++m) {
    const nlohmann::json& primitives = (*meshes)[m]["primitives"];
    for (size_t p = 0; p < primitives.size(); ++p) {
      const nlohmann::json& prim = primitives[p];
      const auto attributes = prim.is_object() ? prim.find("attributes") : prim.end();
      if (!prim.is_object() || attributes == prim.end() || !attributes->is_object()) {
        *problem = "mesh " + std::to_string(m) + " primitive " + std::to_string(p) +
                   " has no attributes object (invalid glTF)";
        return false;
      }
    }
  }
  return true;
}

// The rules a glTF 2.0 loader must check, on the document's top level, before tinygltf reads it
// (tinygltf accepts other versions, unknown required extensions, and drops what it cannot parse).
// Only the members checked here are kept while parsing (in `out_doc`, for check_nothing_dropped).
// `problem` is a phrase for the message.
bool check_document(const unsigned char* text, size_t size, nlohmann::json* out_doc, std::string* problem) {
  using nlohmann::json;
  json& doc = *out_doc;
  try {
    doc = json::parse(text, text + size, [](int depth, json::parse_event_t event, json& parsed) {
      if (depth != 1 || event != json::parse_event_t::key) return true;
      const std::string* key = parsed.get_ptr<const std::string*>();
      return key && (*key == "asset" || *key == "extensionsUsed" || *key == "extensionsRequired" || *key == "meshes" ||
                     *key == "animations" || *key == "skins");
    });
  } catch (const json::exception& e) {
    std::string what = e.what();  // "[json.exception.parse_error.101] parse error at line ..."
    const size_t bracket = what.find("] ");
    if (what.rfind("[json.exception.", 0) == 0 && bracket != std::string::npos) what = what.substr(bracket + 2);
    *problem = "not a readable glTF file: invalid JSON: " + printable_text(what, 300);
    return false;
  }
  if (!doc.is_object()) {
    *problem = "not a glTF file: its JSON is not an object";
    return false;
  }

  // asset.version 2.x; asset.minVersion, if given, at most 2.0.
  const auto asset = doc.find("asset");
  const auto version = asset != doc.end() && asset->is_object() ? asset->find("version") : doc.end();
  if (asset == doc.end() || !asset->is_object() || version == asset->end() || !version->is_string()) {
    *problem = "not a readable glTF file: it has no \"asset\" object with a version (glTF requires one)";
    return false;
  }
  unsigned major = 0, minor = 0;
  const std::string v = version->get<std::string>();
  if (!parse_version(v, &major, &minor)) {
    *problem = "asset.version '" + printable_text(v, 40) + "' is not MAJOR.MINOR (invalid glTF)";
    return false;
  }
  if (major != 2) {
    *problem = "glTF version " + v + ": poselod reads glTF 2.x";
    if (major < 2) *problem += " (glTF 1.0 is a different format: convert it to 2.0 first, e.g. with gltf-pipeline)";
    return false;
  }
  const auto min_version = asset->find("minVersion");
  if (min_version != asset->end()) {
    const std::string mv = min_version->is_string() ? min_version->get<std::string>() : std::string();
    if (!parse_version(mv, &major, &minor)) {
      *problem = "asset.minVersion is not MAJOR.MINOR (invalid glTF)";
      return false;
    }
    if (major > 2 || (major == 2 && minor > 0)) {
      *problem = "asset.minVersion is " + mv + ": the file needs a glTF " + mv + " reader and poselod reads glTF 2.0";
      return false;
    }
  }

  // Extensions: compression first (the most useful message), then the spec's rules.
  std::vector<std::string> used, required;
  if (!read_names(doc, "extensionsUsed", &used, problem) || !read_names(doc, "extensionsRequired", &required, problem))
    return false;
  for (const Compression& c : kCompression) {
    const bool is_required = contains(required, c.name);
    if (is_required || contains(used, c.name)) {
      *problem = std::string(is_required ? "requires " : "uses ") + c.name + " (" + c.what +
                 "), which poselod does not decode: decompress the file first, e.g. " + c.decompress;
      return false;
    }
  }
  for (const std::string& r : required)
    if (!contains(used, r)) {
      *problem = "extensionsRequired lists " + printable_text(r, 80) +
                 " but extensionsUsed does not (invalid glTF: a required extension is also used)";
      return false;
    }
  for (const std::string& r : required)
    if (!supported_required_extension(r)) {
      *problem = "requires the extension " + printable_text(r, 80) +
                 ", which poselod does not implement (a glTF loader must refuse such a file)";
      return false;
    }

  return check_non_empty(doc, "meshes", "mesh", "primitives", problem) &&
         check_non_empty(doc, "animations", "animation", "channels", problem) &&
         check_non_empty(doc, "animations", "animation", "samplers", problem) &&
         check_non_empty(doc, "skins", "skin", "joints", problem) && check_primitives(doc, problem);
}

// tinygltf leaves out, with no error, a primitive or an animation channel it cannot read (a
// channel needs a sampler and a target with a node and a path: KHR_animation_pointer channels
// are among those), and a skin's joint list it cannot read. A file that lost any is refused
// rather than baked without them. `doc` holds what check_document kept.
bool check_nothing_dropped(const nlohmann::json& doc, const tinygltf::Model& model, std::string* problem) {
  const auto meshes = doc.find("meshes");
  for (size_t i = 0; meshes != doc.end() && i < meshes->size() && i < model.meshes.size(); ++i)
    if ((*meshes)[i]["primitives"].size() != model.meshes[i].primitives.size()) {
      *problem = "mesh " + std::to_string(i) + " has a primitive that cannot be read (invalid glTF)";
      return false;
    }
  const auto animations = doc.find("animations");
  for (size_t i = 0; animations != doc.end() && i < animations->size() && i < model.animations.size(); ++i)
    if ((*animations)[i]["channels"].size() != model.animations[i].channels.size()) {
      *problem = "animation " + std::to_string(i) +
                 " has a channel that cannot be read: it needs a sampler and a target with a node and a path "
                 "(KHR_animation_pointer channels are not supported)";
      return false;
    }
  const auto skins = doc.find("skins");
  for (size_t i = 0; skins != doc.end() && i < skins->size() && i < model.skins.size(); ++i)
    if ((*skins)[i]["joints"].size() != model.skins[i].joints.size()) {
      *problem = "skin " + std::to_string(i) + " has joints that cannot be read (invalid glTF)";
      return false;
    }
  return true;
}

// One tinygltf load from bytes (.glb when they start with "glTF", else JSON) with the project's
// callbacks (external files only inside ctx.root, images kept encoded) and the checks every
// loaded file gets.
bool load_bytes(const unsigned char* data, size_t size, const std::string& name, FsContext& ctx,
                const std::string& base_dir, tinygltf::Model* out, std::string* error, std::vector<std::string>* warnings) {
  auto fail = [&](const std::string& problem) {
    *error = printable_text(name + ": " + problem);
    return false;
  };
  if (size > 0xffffffffu) return fail("not a readable glTF file: larger than 4 GB");
  const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const unsigned char* json = data;
  size_t json_size = size;
  if (binary) {
    // The .glb header: magic, version, total length; then the JSON chunk's length and type.
    if (size < 12)
      return fail("not a readable glTF file: the .glb is cut short: its header takes 12 bytes but the file has " +
                  std::to_string(size) + " bytes");
    if (u32_at(data, 4) != 2)
      return fail("not a readable glTF file: binary glTF version " + std::to_string(u32_at(data, 4)) +
                  " (only version 2 is supported)");
    const uint32_t length = u32_at(data, 8);
    if (length > size)
      return fail("not a readable glTF file: the .glb is cut short: its header gives a length of " +
                  std::to_string(length) + " bytes but the file has " + std::to_string(size) + " bytes");
    if (length < 20)
      return fail("not a readable glTF file: the .glb header gives a length of " + std::to_string(length) +
                  " bytes, too short for a JSON chunk");
    const uint32_t chunk = u32_at(data, 12);
    if (chunk > length - 20)
      return fail("not a readable glTF file: the .glb JSON chunk of " + std::to_string(chunk) +
                  " bytes runs past the end of the file's " + std::to_string(length) + " bytes");
    if (std::memcmp(data + 16, "JSON", 4) != 0)
      return fail("not a readable glTF file: the .glb does not start with a JSON chunk");
    json = data + 20;
    json_size = chunk;
  } else {
    // glTF JSON is an object: after an optional byte order mark and white space comes '{'.
    size_t i = size >= 3 && std::memcmp(data, "\xef\xbb\xbf", 3) == 0 ? 3 : 0;
    while (i < size && (data[i] == ' ' || data[i] == '\t' || data[i] == '\n' || data[i] == '\r')) ++i;
    if (size == 0) return fail("not a glTF file: it is empty");
    if (i == size) return fail("not a glTF file: it holds only white space");
    if (data[i] != '{')
      return fail("not a glTF file: it starts with neither a JSON object nor the .glb magic \"glTF\" (its first "
                  "bytes: '" +
                  printable_text(std::string(reinterpret_cast<const char*>(data), std::min<size_t>(size, 16))) + "')");
  }
  if (json_depth(json, json_size, kMaxJsonDepth) > kMaxJsonDepth)
    return fail("not a readable glTF file: its JSON is nested more than " + std::to_string(kMaxJsonDepth) +
                " levels deep");
  std::string problem;
  nlohmann::json doc;
  if (!check_document(json, json_size, &doc, &problem)) return fail(problem);

  tinygltf::TinyGLTF loader;
  tinygltf::FsCallbacks fs{&fs_file_exists, &fs_expand, &fs_read, &fs_write, &ctx};
  loader.SetFsCallbacks(fs);
  loader.SetImageLoader(&keep_image_bytes, nullptr);
  std::string err, warn;
  tinygltf::Model model;
  const bool ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, data, unsigned(size), base_dir)
                         : loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(data),
                                                      unsigned(size), base_dir);
  if (!ctx.refused.empty())
    return fail("refers to '" + printable_text(ctx.refused, 300) + "', which is outside the input file's folder");
  if (!ok)
    return fail("not a readable glTF file: " +
                (err.empty() ? std::string("unknown error") : printable_text(first_line(err), 300)));
  if (!check_nothing_dropped(doc, model, &problem)) return fail(problem);
  if (warnings && !warn.empty()) {
    std::istringstream lines(warn);
    for (std::string line; std::getline(lines, line);)
      if (!line.empty()) warnings->push_back(printable_text(line, 300));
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

bool supported_required_extension(const std::string& extension) {
  for (const char* s : kSupportedRequired) {
    const size_t n = std::strlen(s);
    if (s[n - 1] == '_' ? extension.compare(0, n, s) == 0 && extension.size() > n : extension == s) return true;
  }
  return false;
}

std::string printable_text(const std::string& text, size_t max_bytes) {
  std::string out;
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const size_t n = text.size();
  for (size_t i = 0; i < n;) {
    const unsigned char c = p[i];
    size_t length = 1;
    bool keep = c >= 0x20 && c < 0x7f;
    if (c >= 0xc2 && c <= 0xf4) {
      // A well-formed UTF-8 sequence (no overlong form, surrogate or code point past U+10FFFF) of a
      // character that is not a C1 control or a line or paragraph separator.
      length = c < 0xe0 ? 2 : c < 0xf0 ? 3 : 4;
      uint32_t cp = c & (length == 2 ? 0x1fu : length == 3 ? 0x0fu : 0x07u);
      keep = i + length <= n;
      for (size_t k = 1; keep && k < length; ++k) {
        keep = (p[i + k] & 0xc0) == 0x80;
        cp = (cp << 6) | (p[i + k] & 0x3fu);
      }
      keep = keep && !(length == 3 && cp < 0x800) && !(length == 4 && (cp < 0x10000 || cp > 0x10ffff)) &&
             !(cp >= 0xd800 && cp <= 0xdfff) && !(cp >= 0x80 && cp < 0xa0) && cp != 0x2028 && cp != 0x2029;
      if (!keep) length = 1;
    }
    char escaped[5];
    if (!keep) std::snprintf(escaped, sizeof(escaped), "\\x%02x", unsigned(c));
    const size_t add = keep ? length : 4;
    if (out.size() + add > max_bytes) {
      out += "...";
      break;
    }
    if (keep)
      out.append(text, i, length);
    else
      out += escaped;
    i += length;
  }
  return out;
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
  // tinygltf writes an empty required array as null or leaves it out: either is invalid glTF.
  for (size_t i = 0; i < model.meshes.size(); ++i)
    if (model.meshes[i].primitives.empty()) {
      *error = path + ": cannot write mesh " + std::to_string(i) +
               ": it has no primitives (glTF requires at least one)";
      return false;
    }
  for (size_t i = 0; i < model.animations.size(); ++i)
    if (model.animations[i].channels.empty() || model.animations[i].samplers.empty()) {
      *error = path + ": cannot write animation " + std::to_string(i) + ": it has no " +
               (model.animations[i].channels.empty() ? "channels" : "samplers") + " (glTF requires at least one)";
      return false;
    }
  for (size_t i = 0; i < model.skins.size(); ++i)
    if (model.skins[i].joints.empty()) {
      *error = path + ": cannot write skin " + std::to_string(i) + ": it has no joints (glTF requires at least one)";
      return false;
    }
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
    mend_compressed_json(out, 2);
  } else if (out->size() >= 20 && out->compare(16, 4, "JSON") == 0 && u32_at(bytes_of(*out), 12) <= out->size() - 20) {
    // .glb: mend the JSON chunk, then frame it again (padded with spaces to 4 bytes).
    const uint32_t json_size = u32_at(bytes_of(*out), 12);
    std::string text = out->substr(20, json_size);
    const bool nulls = mend_null_objects(&text, -1);
    if (mend_compressed_json(&text, -1) || nulls) {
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

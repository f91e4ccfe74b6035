// SPDX-License-Identifier: MIT
#include "inspect_command.h"

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "cli/command_line.h"
#include "poselod/playback/impl/crc32.h"
#include "poselod/playback/plod_decoder.h"

namespace poselod {
namespace {

const char* kUsage =
    "usage: poselod inspect FILE.plod [options]\n"
    "\n"
    "Prints the stream's header, skins, meshes and level error tables and the chunk list, checks\n"
    "every checksum, and decodes the stream as an engine would to validate every split.\n";

const char* chunk_name(uint32_t type) {
  switch (type) {
    case 1: return "SKINS";
    case 2: return "MESH";
    case 3: return "LEVELS";
    case 4: return "BASE";
    case 5: return "SPLITS";
    case 6: return "END";
    default: return "?";
  }
}

uint32_t u32(const std::vector<uint8_t>& b, size_t at) {
  return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 | uint32_t(b[at + 3]) << 24;
}

int failure(const std::string& path, const std::string& message) {
  std::fprintf(stderr, "poselod: error: %s: %s\n", path.c_str(), message.c_str());
  return 1;
}

}  // namespace

int inspect_main(const std::vector<std::string>& args) {
  std::vector<std::string> files;
  size_t chunk_rows = 40;
  bool quiet = false;
  CommandLine cli("inspect", kUsage);
  cli.positionals(&files);
  cli.value("--chunks", [&](const std::string& v) { chunk_rows = v == "all" ? SIZE_MAX : std::stoull(v); }, "all|N",
            "chunk rows to print (the first N and the last)",
            custom([](std::string& v) { size_t n = 0; return v == "all" || parse_size(v, &n); },
                   "needs all or a number"))
      ->default_str(std::to_string(chunk_rows));
  cli.flag("-q,--quiet", &quiet, "print nothing; the exit code says whether the stream is valid");
  const int parsed = cli.parse(args);
  if (parsed != 0) return parsed == kHelpShown ? 0 : parsed;
  if (files.size() > 1) return cli.usage_error("inspect takes one file");
  if (files.empty()) return cli.usage_error("inspect needs a .plod file");
  const std::string path = files[0];
  std::ifstream in(path, std::ios::binary);
  if (!in) return failure(path, "cannot open the file");
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto out = [&](const char* fmt, auto... a) {
    if (!quiet) std::printf(fmt, a...);
  };

  // Framing: the header and every chunk header and checksum, independent of the decoder.
  if (bytes.size() < 48 || std::string(bytes.begin(), bytes.begin() + 4) != "PLOD")
    return failure(path, "not a .plod stream (no PLOD header)");
  const uint32_t version = uint32_t(bytes[4] | bytes[5] << 8), flags = uint32_t(bytes[6] | bytes[7] << 8);
  const bool header_ok = crc32(bytes.data(), 44) == u32(bytes, 44);
  out("%s: .plod version %u, %zu bytes (header says %u), %u meshes, %u skins, %u chunks, largest chunk %u bytes\n",
      path.c_str(), version, bytes.size(), u32(bytes, 28), u32(bytes, 12), u32(bytes, 16), u32(bytes, 20), u32(bytes, 24));
  out("  flags: %s; header checksum %s\n", flags & 1 ? "subset placement (one vertex buffer for all levels)" : "vertex updates",
      header_ok ? "ok" : "MISMATCH");
  struct Row {
    size_t offset;
    uint32_t type, mesh, payload, crc;
    bool ok;
  };
  std::vector<Row> rows;
  size_t bad_crc = 0;
  bool framing_ok = true;
  for (size_t at = 48; at < bytes.size();) {
    if (bytes.size() - at < 16) {
      framing_ok = false;
      break;
    }
    Row r{at, u32(bytes, at), u32(bytes, at + 4), u32(bytes, at + 8), u32(bytes, at + 12), false};
    const size_t padded = (size_t(r.payload) + 3) & ~size_t(3);
    if (padded > bytes.size() - at - 16) {
      framing_ok = false;
      break;
    }
    r.ok = crc32(bytes.data() + at + 16, r.payload) == r.crc;
    bad_crc += r.ok ? 0 : 1;
    rows.push_back(r);
    at += 16 + padded;
  }

  // Content: decode as an engine would.
  PlodDecoder decoder;
  for (size_t at = 0; at < bytes.size() && decoder.status() == Status::kOk; at += 65536)
    (void)decoder.feed(bytes.data() + at, std::min<size_t>(65536, bytes.size() - at));

  for (size_t s = 0; s < decoder.skins().size(); ++s) {
    const PlodSkin& skin = decoder.skins()[s];
    out("skin %zu: %zu joints", s, skin.joints.size());
    for (size_t j = 0; j < skin.joints.size() && j < 6; ++j) out("%s%s", j ? ", " : " (", skin.joints[j].c_str());
    out("%s\n", skin.joints.size() > 6 ? ", ...)" : skin.joints.empty() ? "" : ")");
  }
  for (uint32_t m = 0; m < decoder.mesh_count(); ++m) {
    const PlodMeshInfo& i = decoder.mesh_info(m);
    if (i.vertex_count == 0 && i.name.empty()) continue;  // never declared (stream cut short)
    out("mesh %u '%s' (node '%s', skin %d): %u vertices (%u in the base), %u triangles, %u materials, %u splits "
        "(%u received)\n",
        m, i.name.c_str(), i.node.c_str(), i.skin, i.vertex_count, i.base_vertex_count, i.triangle_count,
        i.material_count, i.split_count, decoder.splits_received(m));
    out("  vertex: %u floats (position", i.float_stride);
    for (const PlodAttribute& a : i.attributes) out(", %s %u", a.name.c_str(), unsigned(a.component_count));
    out("), %u influences\n", i.influence_count);
    if (!i.levels.empty()) {
      out("  levels (pose-aware error measured at bake, model units):\n    %8s %10s %12s\n", "splits", "triangles", "error");
      for (const LevelError& e : i.levels) out("    %8u %10u %12.6g\n", e.splits, e.triangles, double(e.error));
    }
  }
  out("chunks:\n  %6s %10s %-7s %5s %9s %10s\n", "#", "offset", "type", "mesh", "bytes", "checksum");
  for (size_t k = 0; k < rows.size(); ++k) {
    if (k >= chunk_rows && k + 1 != rows.size()) {
      if (k == chunk_rows) out("  %6s\n", "...");
      if (rows[k].ok) continue;  // bad chunks are always listed
    }
    const Row& r = rows[k];
    char mesh[16];
    std::snprintf(mesh, sizeof(mesh), r.mesh == 0xFFFFFFFFu ? "-" : "%u", r.mesh);
    out("  %6zu %10zu %-7s %5s %9u 0x%08x %s\n", k + 1, r.offset, chunk_name(r.type), mesh, r.payload, r.crc,
        r.ok ? "ok" : "MISMATCH");
  }

  std::string problem;
  if (!header_ok)
    problem = "header checksum mismatch";
  else if (bad_crc > 0)
    problem = std::to_string(bad_crc) + " chunk checksum(s) do not match";
  else if (!framing_ok)
    problem = "the stream is cut short inside a chunk (truncated file)";
  else if (decoder.status() != Status::kOk)
    problem = decoder.message();
  else if (!decoder.complete())
    problem = "the stream ends before its END chunk (truncated file)";
  if (!problem.empty()) return failure(path, problem);
  out("stream valid: %zu chunks, every checksum matches, every split of every mesh validates\n", rows.size());
  return 0;
}

}  // namespace poselod

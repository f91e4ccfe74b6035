// SPDX-License-Identifier: MIT
#include "inspect_command.h"

#include <zstd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "cli/command_line.h"
#include "poselod/playback/impl/plod_codec.h"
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

struct InspectOptions {
  std::vector<std::string> files;
  size_t chunk_rows = 40;
  bool quiet = false;
};

void declare_inspect_options(CommandLine* cli, InspectOptions* o) {
  cli->positionals(&o->files);
  cli->value("--chunks", [o](const std::string& v) { o->chunk_rows = v == "all" ? SIZE_MAX : std::stoull(v); }, "all|N",
             "chunk rows to print (the first N and the last)",
             custom([](std::string& v) { size_t n = 0; return v == "all" || parse_size(v, &n); },
                    "needs all or a number"))
      ->default_str(std::to_string(o->chunk_rows));
  cli->flag("-q,--quiet", &o->quiet, "print nothing; the exit code says whether the stream is valid");
}

// printf, unless quiet.
struct Printer {
  bool quiet;
  template <typename... Args>
  void operator()(const char* fmt, Args... a) const {
    if (!quiet) std::printf(fmt, a...);
  }
};

struct Row {
  size_t offset;
  uint32_t type, mesh, payload, crc;
  bool ok;
  // SPLITS chunks with a good checksum: their first split, count and the first split's error.
  uint32_t first_split = 0, split_count = 0;
  float error = 0;
  bool splits = false;
};

// A SPLITS payload's first split and count (its first two words) and its first split's error
// (the first value of its last section, the errors, coded against kPlodErrorStart), when the
// payload decompresses (its raw size, then one zstd frame of that size, within the header's
// largest) and holds them.
void read_splits_fields(const std::vector<uint8_t>& bytes, uint32_t max_raw, std::vector<uint8_t>* scratch, Row* r) {
  if (r->type != 5 || !r->ok || r->payload < 4) return;
  const uint8_t* stored = bytes.data() + r->offset + 16;
  const uint32_t raw = u32(bytes, r->offset + 16);
  if (raw < 8 || raw > max_raw || ZSTD_getFrameContentSize(stored + 4, r->payload - 4) != raw) return;
  scratch->resize(raw);
  const size_t got = ZSTD_decompress(scratch->data(), raw, stored + 4, r->payload - 4);
  if (ZSTD_isError(got) || got != raw) return;
  r->first_split = u32(*scratch, 0);
  r->split_count = u32(*scratch, 4);
  if (r->split_count == 0) return;
  size_t at = 8;
  for (size_t k = 0; k + 1 < kPlodSplitSections; ++k) {
    if (raw - at < 4 || u32(*scratch, at) > raw - at - 4) return;
    at += 4 + u32(*scratch, at);
  }
  if (raw - at < 4) return;
  const size_t end = at + 4 + std::min<size_t>(u32(*scratch, at), raw - at - 4);
  uint32_t value = 0;
  bool last = false;
  for (size_t k = at + 4, shift = 0; k < end && shift < 21 && !last; ++k, shift += 7) {
    value |= uint32_t((*scratch)[k] & 0x7F) << shift;
    last = !((*scratch)[k] & 0x80);
  }
  if (!last || value > kPlodErrorStart) return;
  r->error = plod_decode_error(uint16_t(kPlodErrorStart - value));
  r->splits = true;
}

// The header's fields and whether its checksum matches.
bool print_header(const std::string& path, const std::vector<uint8_t>& bytes, const Printer& out) {
  const uint32_t version = uint32_t(bytes[4] | bytes[5] << 8), flags = uint32_t(bytes[6] | bytes[7] << 8);
  const bool header_ok = crc32(bytes.data(), 44) == u32(bytes, 44);
  out("%s: .plod version %u, %zu bytes (header says %u), %u meshes, %u skins, %u chunks, largest chunk %u bytes "
      "(%u uncompressed)\n", path.c_str(), version, bytes.size(), u32(bytes, 28), u32(bytes, 12), u32(bytes, 16),
      u32(bytes, 20), u32(bytes, 24), u32(bytes, 32));
  out("  flags: %s; header checksum %s\n", flags & 1 ? "subset placement (one vertex buffer for all levels)" : "vertex updates",
      header_ok ? "ok" : "MISMATCH");
  return header_ok;
}

// Every chunk header and checksum; false when the stream ends inside a chunk.
bool read_chunk_rows(const std::vector<uint8_t>& bytes, std::vector<Row>* rows, size_t* bad_crc) {
  std::vector<uint8_t> scratch;
  const uint32_t max_raw = std::min<uint32_t>(u32(bytes, 32), 1u << 30);  // the header's, as the decoder bounds it
  for (size_t at = 48; at < bytes.size();) {
    if (bytes.size() - at < 16) return false;
    Row r{at, u32(bytes, at), u32(bytes, at + 4), u32(bytes, at + 8), u32(bytes, at + 12), false};
    const size_t padded = (size_t(r.payload) + 3) & ~size_t(3);
    if (padded > bytes.size() - at - 16) return false;
    r.ok = crc32(bytes.data() + at + 16, r.payload) == r.crc;
    *bad_crc += r.ok ? 0 : 1;
    read_splits_fields(bytes, max_raw, &scratch, &r);
    rows->push_back(r);
    at += 16 + padded;
  }
  return true;
}

void decode_stream(const std::vector<uint8_t>& bytes, PlodDecoder* decoder) {
  for (size_t at = 0; at < bytes.size() && decoder->status() == Status::kOk; at += 65536)
    (void)decoder->feed(bytes.data() + at, std::min<size_t>(65536, bytes.size() - at));
}

void print_skins(const PlodDecoder& decoder, const Printer& out) {
  for (size_t s = 0; s < decoder.skins().size(); ++s) {
    const PlodSkin& skin = decoder.skins()[s];
    out("skin %zu: %zu joints", s, skin.joints.size());
    for (size_t j = 0; j < skin.joints.size() && j < 6; ++j) out("%s%s", j ? ", " : " (", skin.joints[j].c_str());
    out("%s\n", skin.joints.size() > 6 ? ", ...)" : skin.joints.empty() ? "" : ")");
  }
}

void print_meshes(const PlodDecoder& decoder, const Printer& out) {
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
    out("  quantized: positions %u bits (step %.3g), largest error it adds %.3g (model units, over the sampled poses; "
        "in every level error)\n", i.vertex_code.position_bits, double(i.vertex_code.step), double(i.quantization_error));
    out("  bounding sphere over the sampled poses: centre (%.6g, %.6g, %.6g), radius %.6g (model units); %.6g world "
        "units per model unit\n", double(i.bounds[0]), double(i.bounds[1]), double(i.bounds[2]), double(i.bounds[3]),
        double(i.world_scale));
    if (!i.levels.empty()) {
      out("  levels (pose-aware error measured at bake, model units):\n    %8s %10s %12s\n", "splits", "triangles", "error");
      for (const LevelError& e : i.levels) out("    %8u %10u %12.6g\n", e.splits, e.triangles, double(e.error));
    }
  }
}

// The first `chunk_rows` rows, the last and every bad one.
void print_chunks(const std::vector<Row>& rows, size_t chunk_rows, const Printer& out) {
  // SPLITS rows add their splits and the first one's error (model units): the writer puts the
  // meshes' chunks largest error first (world units).
  out("chunks:\n  %6s %10s %-7s %5s %9s %10s %-8s %s\n", "#", "offset", "type", "mesh", "bytes", "checksum", "", "splits (error)");
  for (size_t k = 0; k < rows.size(); ++k) {
    if (k >= chunk_rows && k + 1 != rows.size()) {
      if (k == chunk_rows) out("  %6s\n", "...");
      if (rows[k].ok) continue;  // bad chunks are always listed
    }
    const Row& r = rows[k];
    char mesh[16];
    std::snprintf(mesh, sizeof(mesh), r.mesh == 0xFFFFFFFFu ? "-" : "%u", r.mesh);
    char splits[64] = "";
    if (r.splits)
      std::snprintf(splits, sizeof(splits), "%u..%u (%.4g)", r.first_split, r.first_split + r.split_count - 1, double(r.error));
    out("  %6zu %10zu %-7s %5s %9u 0x%08x %-8s %s\n", k + 1, r.offset, chunk_name(r.type), mesh, r.payload, r.crc,
        r.ok ? "ok" : "MISMATCH", splits);
  }
}

// The first problem of the stream, in the order framing, content; empty when it is valid.
std::string stream_problem(bool header_ok, size_t bad_crc, bool framing_ok, const PlodDecoder& decoder) {
  if (!header_ok) return "header checksum mismatch";
  if (bad_crc > 0) return std::to_string(bad_crc) + " chunk checksum(s) do not match";
  if (!framing_ok) return "the stream is cut short inside a chunk (truncated file)";
  if (decoder.status() != Status::kOk) return decoder.message();
  if (!decoder.complete()) return "the stream ends before its END chunk (truncated file)";
  return std::string();
}

int run_inspect(const std::string& path, size_t chunk_rows, bool quiet) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return failure(path, "cannot open the file");
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const Printer out{quiet};

  // Framing: the header and every chunk header and checksum, independent of the decoder.
  if (bytes.size() < 48 || std::string(bytes.begin(), bytes.begin() + 4) != "PLOD")
    return failure(path, "not a .plod stream (no PLOD header)");
  const bool header_ok = print_header(path, bytes, out);
  std::vector<Row> rows;
  size_t bad_crc = 0;
  const bool framing_ok = read_chunk_rows(bytes, &rows, &bad_crc);

  // Content: decode as an engine would.
  PlodDecoder decoder;
  decode_stream(bytes, &decoder);
  print_skins(decoder, out);
  print_meshes(decoder, out);
  print_chunks(rows, chunk_rows, out);

  const std::string problem = stream_problem(header_ok, bad_crc, framing_ok, decoder);
  if (!problem.empty()) return failure(path, problem);
  out("stream valid: %zu chunks, every checksum matches, every split of every mesh validates\n", rows.size());
  return 0;
}

}  // namespace

int inspect_main(const std::vector<std::string>& args) {
  InspectOptions o;
  CommandLine cli("inspect", kUsage);
  declare_inspect_options(&cli, &o);
  const int parsed = cli.parse(args);
  if (parsed != 0) return parsed == kHelpShown ? 0 : parsed;
  if (o.files.size() > 1) return cli.usage_error("inspect takes one file");
  if (o.files.empty()) return cli.usage_error("inspect needs a .plod file");
  return run_inspect(o.files[0], o.chunk_rows, o.quiet);
}

}  // namespace poselod

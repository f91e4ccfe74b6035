// SPDX-License-Identifier: MIT
// make_plod_mutants RAW_SEEDS_DIR OUT_DIR [PER_SEED]
// Corrupted streams whose checksums and zstd frames are all valid, so that they reach the
// readers' parsers: each raw-form seed (plod_raw_form.h, written by make_plod_seeds) mutated
// PER_SEED times (default 40; bytes flipped, words set to edge values, in the payloads only),
// compressed again with from_raw_form, and decoded by PlodDecoder. Writes OUT_DIR/NNNN.plod and
// OUT_DIR/verdicts.txt, a line "FILE ACCEPTED COMPLETE" (0/1 each: no error while feeding the
// whole file; complete()) per mutant, which the JavaScript reader is checked against
// (tests/viewer/check_plod_mutants.mjs). Deterministic: the same seeds give the same files.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "plod_raw_form.h"
#include "poselod/playback/plod_decoder.h"

using namespace poselod;

namespace {

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// Offsets of the payload bytes of a raw-form stream (after the header and each chunk header).
std::vector<size_t> payload_bytes(const std::vector<uint8_t>& raw) {
  std::vector<size_t> at;
  size_t pos = kPlodHeaderBytes;
  while (pos + kPlodChunkHeaderBytes <= raw.size()) {
    uint32_t n;
    std::memcpy(&n, &raw[pos + 8], 4);
    const size_t begin = pos + kPlodChunkHeaderBytes, end = std::min(raw.size(), begin + n);
    for (size_t k = begin; k < end; ++k) at.push_back(k);
    pos = begin + ((size_t(n) + 3) & ~size_t(3));
  }
  return at;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: make_plod_mutants RAW_SEEDS_DIR OUT_DIR [PER_SEED]\n");
    return 2;
  }
  const std::string seeds = argv[1], out = argv[2];
  const int per_seed = argc > 3 ? std::atoi(argv[3]) : 40;
  std::vector<std::string> names;
  if (DIR* d = opendir(seeds.c_str())) {
    while (dirent* e = readdir(d))
      if (std::strstr(e->d_name, ".plod")) names.push_back(e->d_name);
    closedir(d);
  }
  std::sort(names.begin(), names.end());
  if (names.empty()) {
    std::fprintf(stderr, "make_plod_mutants: no .plod seeds in %s\n", seeds.c_str());
    return 1;
  }
  std::ofstream verdicts(out + "/verdicts.txt");
  int made = 0;
  for (size_t s = 0; s < names.size(); ++s) {
    const std::vector<uint8_t> raw = read_file(seeds + "/" + names[s]);
    const std::vector<size_t> payload = payload_bytes(raw);
    if (payload.empty()) continue;
    std::mt19937 rng(uint32_t(1000 + s));
    for (int k = 0; k < per_seed; ++k) {
      std::vector<uint8_t> m = raw;
      const int edits = 1 + int(rng() % 3);
      for (int e = 0; e < edits; ++e) {
        const size_t at = payload[rng() % payload.size()];
        if (rng() % 2) {
          m[at] ^= uint8_t(1u << (rng() % 8));
        } else {
          static const uint32_t kValues[] = {0, 1, 2, 127, 128, 255, 256, 65535, 65536, 0x7FFFFFFFu, 0xFFFFFFFFu};
          const uint32_t v = rng() % 4 ? kValues[rng() % 11] : uint32_t(rng());
          for (int b = 0; b < 4 && at + size_t(b) < m.size(); ++b) m[at + size_t(b)] = uint8_t(v >> (8 * b));
        }
      }
      const std::vector<uint8_t> stream = fuzz::from_raw_form(m.data(), m.size());
      PlodDecoder d;
      const bool accepted = d.feed(stream.data(), stream.size()) == Status::kOk;
      char name[32];
      std::snprintf(name, sizeof(name), "%04d.plod", made++);
      std::ofstream f(out + "/" + name, std::ios::binary);
      f.write(reinterpret_cast<const char*>(stream.data()), std::streamsize(stream.size()));
      verdicts << name << ' ' << (accepted ? 1 : 0) << ' ' << (d.complete() ? 1 : 0) << '\n';
    }
  }
  std::printf("make_plod_mutants: %d mutants of %zu seeds in %s\n", made, names.size(), out.c_str());
  return 0;
}

// SPDX-License-Identifier: MIT
#pragma once

// What the misuse tests of the playback library share (test_playback_misuse.cpp,
// test_decoder_misuse.cpp, test_lod_misuse.cpp): the sentinel that shows writes, the leg they
// play, and checks on a refusal's Status and message.

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "support/progressive_support.h"

namespace poselod {
namespace misuse_test {

constexpr uint32_t kSentinel = 0xA5A5A5A5u;

// A skinned leg with optimal placement (vertex updates present), baked once.
inline const test::Baked& leg() {
  static const test::Baked baked = [] {
    const ProceduralRig rig = make_leg();
    return test::bake(rig.mesh, SkinningPoses::make_bind_pose(2), Method::kStatic, Placement::kOptimal, 0);
  }();
  return baked;
}

template <class T>
bool all_equal(const std::vector<T>& v, T value, size_t from = 0) {
  return std::all_of(v.begin() + long(from), v.end(), [&](T x) { return x == value; });
}

// An error whose name (to_string) has `word`.
inline bool names(Status s, const char* word) {
  return s != Status::kOk && std::string(to_string(s)).find(word) != std::string::npos;
}
inline bool says(const std::string& message, const char* words) { return message.find(words) != std::string::npos; }

}  // namespace misuse_test
}  // namespace poselod

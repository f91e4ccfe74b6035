// SPDX-License-Identifier: MIT
#pragma once

// The bad-input matrix's inputs (test_bad_input_matrix.cpp runs them; its cases by topic there, in
// test_bad_input_geometry.cpp and in test_bad_input_skins.cpp): the procedural leg as a .glb split
// into its JSON and BIN chunks, edits of either, and the files each case writes.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace poselod {
namespace test {
namespace matrix {

using json = nlohmann::json;

// A .glb split into its JSON and BIN chunks (the BIN chunk with its padding).
struct Glb {
  json doc;
  std::string bin;
};

// The little-endian 32-bit value at byte `at` of `s`.
uint32_t read_u32(const std::string& s, size_t at);

// The .glb container around a JSON text and a BIN chunk, with correct lengths and padding.
std::string pack(const std::string& json_text, const std::string& bin);
std::string pack(const Glb& g);

// The procedural leg (skinned, animated) as a .glb, and split.
std::string leg_bytes();
Glb leg();

// The leg's one primitive, the accessor index of its attribute NAME, accessor I, the buffer view
// of accessor I.
json& prim(Glb& g);
int attribute(Glb& g, const char* name);
json& accessor(Glb& g, int i);
json& view_of(Glb& g, int accessor_index);

// Byte offset in the BIN chunk of element `index` of a tightly packed accessor.
size_t element_at(Glb& g, int accessor_index, size_t index, size_t element_size);

// Appends raw bytes as a new buffer view of buffer 0; returns the view's index.
int add_view(Glb& g, const std::string& bytes);
// Appends raw bytes as a new accessor on a new buffer view; returns the accessor's index.
int add_accessor(Glb& g, const std::string& bytes, int component_type, const char* type, size_t count);

template <class T>
std::string raw(const std::vector<T>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

uint32_t vertex_count(Glb& g);

struct Case {
  const char* name;
  // Words the one-line error must contain, separated by '|'; nullptr: the bake must succeed.
  const char* expect;
  std::function<std::string(const std::string& dir)> make;  // writes the input in dir, returns its path
  const char* warning = nullptr;  // accepted cases: words one "warning:" line must contain, '|'-separated
};

// Writes `bytes` as dir/in.glb.
std::function<std::string(const std::string&)> glb_file(std::function<std::string()> bytes);
// Writes the leg after `edit` as dir/in.glb.
std::function<std::string(const std::string&)> edited(std::function<void(Glb&)> edit);
// Writes `text` as dir/in.gltf.
std::function<std::string(const std::string&)> gltf_file(const std::string& text);

// The cases of accessors and buffer views, primitive modes, positions and topology.
std::vector<Case> geometry_cases();
// The cases of skins and weights, animations and the node hierarchy.
std::vector<Case> skin_cases();

}  // namespace matrix
}  // namespace test
}  // namespace poselod

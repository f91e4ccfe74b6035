// SPDX-License-Identifier: MIT
#include "poselod/offline/plod_quantize.h"

#include <algorithm>
#include <cmath>

namespace poselod {
namespace {

bool is_morph_position(const std::string& name) {
  const std::string tail = "/POSITION";
  return name.rfind("TARGET", 0) == 0 && name.size() > tail.size() &&
         name.compare(name.size() - tail.size(), tail.size(), tail) == 0;
}

// Each float column's range over every record the data holds.
void ranges(const ProgressiveMeshData& d, std::vector<float>* lo, std::vector<float>* hi) {
  const uint32_t stride = d.float_stride;
  lo->assign(stride, HUGE_VALF);
  hi->assign(stride, -HUGE_VALF);
  for (const std::vector<float>* f : {&d.vertex_floats, &d.update_fine_floats})
    for (size_t i = 0; i < f->size(); ++i) {
      const uint32_t k = uint32_t(i % stride);
      (*lo)[k] = std::min((*lo)[k], (*f)[i]);
      (*hi)[k] = std::max((*hi)[k], (*f)[i]);
    }
  for (uint32_t k = 0; k < stride; ++k)
    if (!((*lo)[k] <= (*hi)[k])) (*lo)[k] = (*hi)[k] = 0;
}

// The step of a grid of `bits` over [lo, hi]: rounded up so that lo + (2^bits - 1) * step >= hi.
float grid_step(float lo, float hi, uint32_t bits) {
  const double span = double(hi) - double(lo);
  if (!(span > 0)) return 0;
  float s = float(span / double((1u << bits) - 1));
  while (double(lo) + double((1u << bits) - 1) * double(s) < double(hi)) s = std::nextafter(s, HUGE_VALF);
  return s;
}

}  // namespace

std::array<float, 6> plod_position_box(const ProgressiveMeshData& d) {
  std::array<float, 6> box = {HUGE_VALF, HUGE_VALF, HUGE_VALF, -HUGE_VALF, -HUGE_VALF, -HUGE_VALF};
  const uint32_t stride = d.float_stride;
  for (const std::vector<float>* f : {&d.vertex_floats, &d.update_fine_floats})
    for (size_t v = 0; (v + 1) * stride <= f->size(); ++v)
      for (int k = 0; k < 3; ++k) {
        box[size_t(k)] = std::min(box[size_t(k)], (*f)[v * stride + size_t(k)]);
        box[size_t(k) + 3] = std::max(box[size_t(k) + 3], (*f)[v * stride + size_t(k)]);
      }
  return box;
}

PlodVertexCode plod_vertex_code(const ProgressiveMeshData& d, const PlodQuantization& q, const std::array<float, 6>& box) {
  std::vector<float> lo, hi;
  ranges(d, &lo, &hi);
  PlodVertexCode code;
  code.position_bits = q.position_bits;
  code.weight_bits = q.weight_bits;
  const bool empty = !(box[0] <= box[3] && box[1] <= box[4] && box[2] <= box[5]);
  const float side = empty ? 0.0f : std::max({box[3] - box[0], box[4] - box[1], box[5] - box[2]});
  for (int k = 0; k < 3; ++k) code.origin[k] = empty ? 0.0f : box[size_t(k)];
  code.step = 0;
  for (int k = 0; k < 3; ++k) code.step = std::max(code.step, grid_step(code.origin[k], code.origin[k] + side, q.position_bits));
  uint32_t c = 3;
  for (const VertexAttribute& v : d.layout) {
    PlodAttributeCode a;
    a.components = uint8_t(v.component_count);
    if (v.kind == AttributeKind::kNormal && v.component_count == 3) {
      a.encoding = PlodEncoding::kOctahedral;
      a.bits = uint8_t(q.normal_bits);
    } else if (v.kind == AttributeKind::kTangent && (v.component_count == 3 || v.component_count == 4)) {
      a.encoding = v.component_count == 4 ? PlodEncoding::kOctahedralSign : PlodEncoding::kOctahedral;
      a.bits = uint8_t(q.normal_bits);
    } else if (v.kind == AttributeKind::kDiscrete) {
      a.encoding = PlodEncoding::kRaw;
      a.bits = 32;
    } else {
      a.encoding = PlodEncoding::kGrid;
      a.bits = uint8_t(q.generic_bits);
      // Morph position deltas add to positions: the position step where 16 bits reach.
      if (is_morph_position(v.name) && code.step > 0) {
        uint32_t bits = 1;
        for (uint32_t k = 0; k < v.component_count; ++k)
          while (bits < 16 && double(hi[c + k]) - double(lo[c + k]) > double((1u << bits) - 1) * double(code.step)) ++bits;
        a.bits = uint8_t(std::max(bits, q.generic_bits));
      }
      for (uint32_t k = 0; k < v.component_count; ++k) {
        a.lo[k] = lo[c + k];
        a.step[k] = grid_step(lo[c + k], hi[c + k], a.bits);
      }
    }
    code.attributes.push_back(a);
    c += v.component_count;
  }
  code.finish();
  return code;
}

ProgressiveMeshData plod_quantized(const ProgressiveMeshData& d, const PlodVertexCode& code) {
  ProgressiveMeshData out = d;
  const uint32_t stride = d.float_stride, slots = d.influence_count;
  std::vector<uint16_t> lanes(code.lanes);
  for (std::vector<float>* f : {&out.vertex_floats, &out.update_coarse_floats, &out.update_fine_floats})
    for (size_t v = 0; (v + 1) * stride <= f->size(); ++v) {
      code.encode(&(*f)[v * stride], lanes.data());
      code.decode(lanes.data(), &(*f)[v * stride]);
    }
  uint16_t q[8];
  for (std::vector<float>* w : {&out.vertex_weights, &out.update_coarse_weights, &out.update_fine_weights})
    for (size_t v = 0; slots > 0 && (v + 1) * slots <= w->size(); ++v) {
      plod_encode_weights(&(*w)[v * slots], slots, code.weight_total(), q);
      for (uint32_t k = 0; k < slots; ++k) (*w)[v * slots + k] = plod_decode_weight(q[k], code.weight_total());
    }
  for (float& e : out.split_error) e = plod_decode_error(plod_encode_error(e));
  return out;
}

double plod_quantization_error(const ProgressiveMeshData& d, const PlodVertexCode& code, const SkinningPoses* poses) {
  const uint32_t stride = d.float_stride, slots = d.influence_count;
  const bool skinned = poses && poses->pose_count > 0 && slots > 0;
  const size_t pose_count = skinned ? poses->pose_count : 1;
  std::vector<uint16_t> lanes(code.lanes);
  std::vector<float> r(stride);  // a record as decoded
  float wb[8];
  uint16_t q[8];
  double worst = 0;
  const auto records = [&](const std::vector<float>& fa, const std::vector<uint16_t>& ja, const std::vector<float>& wa) {
    for (size_t v = 0; (v + 1) * stride <= fa.size(); ++v) {
      const float* p = &fa[v * stride];
      code.encode(p, lanes.data());
      code.decode(lanes.data(), r.data());
      if (skinned) {
        plod_encode_weights(&wa[v * slots], slots, code.weight_total(), q);
        for (uint32_t k = 0; k < slots; ++k) wb[k] = plod_decode_weight(q[k], code.weight_total());
      }
      for (size_t k = 0; k < pose_count; ++k) {
        double d2 = 0;
        if (!skinned) {
          for (int e = 0; e < 3; ++e) d2 += (double(p[e]) - double(r[e])) * (double(p[e]) - double(r[e]));
        } else {
          double ma[12], mb[12];
          poses->blend(k, &ja[v * slots], &wa[v * slots], slots, ma);
          poses->blend(k, &ja[v * slots], wb, slots, mb);
          for (int e = 0; e < 3; ++e) {
            const double x = ma[e * 4] * p[0] + ma[e * 4 + 1] * p[1] + ma[e * 4 + 2] * p[2] + ma[e * 4 + 3];
            const double y = mb[e * 4] * r[0] + mb[e * 4 + 1] * r[1] + mb[e * 4 + 2] * r[2] + mb[e * 4 + 3];
            d2 += (x - y) * (x - y);
          }
        }
        worst = std::max(worst, d2);
      }
    }
  };
  records(d.vertex_floats, d.vertex_joints, d.vertex_weights);
  records(d.update_fine_floats, d.update_fine_joints, d.update_fine_weights);
  return std::sqrt(worst);
}

}  // namespace poselod

// SPDX-License-Identifier: MIT
#include "preview/embree_scene.h"

#include <cstdint>
#include <cstring>

namespace poselod {
namespace preview {

const char* embree_error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "unrecognized error";
}

void on_embree_error(void* user, RTCError code, const char* message) {
  auto* errors = static_cast<EmbreeErrors*>(user);
  std::lock_guard<std::mutex> lock(errors->mutex);
  if (errors->first.empty()) errors->first = std::string(embree_error_name(code)) + ": " + (message ? message : "");
}

bool device_ok(RTCDevice device, EmbreeErrors* errors, const char* stage, std::string* error) {
  const RTCError code = rtcGetDeviceError(device);
  if (code == RTC_ERROR_NONE) return true;
  std::lock_guard<std::mutex> lock(errors->mutex);
  *error = std::string("Embree error while ") + stage + ": " +
           (errors->first.empty() ? std::string(embree_error_name(code)) : errors->first);
  return false;
}

RTCScene build_scene(RTCDevice device, const PreviewPanel& panel) {
  const size_t vertex_count = panel.positions.size() / 3, triangle_count = panel.indices.size() / 3;
  RTCScene scene = rtcNewScene(device);
  if (!scene) return nullptr;
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  if (!geometry) return scene;  // the caller sees the device error
  // Embree copies: its own buffers are padded for SIMD loads, the caller's vectors are not.
  auto* vertices = static_cast<float*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), vertex_count));
  auto* indices = static_cast<uint32_t*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), triangle_count));
  if (vertices && indices) {
    std::memcpy(vertices, panel.positions.data(), panel.positions.size() * sizeof(float));
    std::memcpy(indices, panel.indices.data(), panel.indices.size() * sizeof(uint32_t));
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene, geometry);
  }
  rtcReleaseGeometry(geometry);  // the scene holds its own reference
  rtcCommitScene(scene);
  return scene;
}

}  // namespace preview
}  // namespace poselod

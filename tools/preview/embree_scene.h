// SPDX-License-Identifier: MIT
#pragma once

// Embree 3 plumbing of the preview renderer: a device whose errors are collected into a message,
// owning handles, and one scene per panel (Embree copies the triangles into its own padded
// buffers). Not thread-safe to build; a committed scene may be traced from many threads.

#include <embree3/rtcore.h>

#include <mutex>
#include <string>
#include <vector>

#include "preview/raycast_renderer.h"

namespace poselod {
namespace preview {

const char* embree_error_name(RTCError code);

// Collects the first message Embree reports through its error callback.
struct EmbreeErrors {
  std::mutex mutex;
  std::string first;
};

// The device's error callback; `user` is an EmbreeErrors.
void on_embree_error(void* user, RTCError code, const char* message);

struct DeviceHandle {
  RTCDevice device = nullptr;
  DeviceHandle() = default;
  DeviceHandle(const DeviceHandle&) = delete;
  DeviceHandle& operator=(const DeviceHandle&) = delete;
  ~DeviceHandle() {
    if (device) rtcReleaseDevice(device);
  }
};

struct SceneHandles {
  std::vector<RTCScene> scenes;
  SceneHandles() = default;
  SceneHandles(const SceneHandles&) = delete;
  SceneHandles& operator=(const SceneHandles&) = delete;
  ~SceneHandles() {
    for (RTCScene s : scenes)
      if (s) rtcReleaseScene(s);
  }
};

// False (with "Embree error while STAGE: ..." in `error`) when the device reports an error
// since the last check.
bool device_ok(RTCDevice device, EmbreeErrors* errors, const char* stage, std::string* error);

// A committed scene of the panel's triangles (validated before: indices in range); null when
// Embree cannot create one (the device holds the error). The caller releases it.
RTCScene build_scene(RTCDevice device, const PreviewPanel& panel);

}  // namespace preview
}  // namespace poselod

// SPDX-License-Identifier: MIT
// tinygltf's implementation, compiled into the glTF import fuzzer with the fuzzer's
// instrumentation (the project links Debian's prebuilt library instead). Images are never
// decoded or encoded by the project (gltf_io.cpp keeps their bytes), so the fuzzer's build leaves
// stb out of every file (TINYGLTF_NO_STB_IMAGE and TINYGLTF_NO_STB_IMAGE_WRITE on its command line).
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>

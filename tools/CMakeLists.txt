# SPDX-License-Identifier: MIT
# glTF reading and writing (tinygltf), the procedural test characters, and the `poselod` command.
add_library(poselod_gltf STATIC
  gltf/gltf_accessors.cpp
  gltf/gltf_export.cpp
  gltf/gltf_import.cpp
  gltf/gltf_io.cpp)
target_include_directories(poselod_gltf PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(poselod_gltf PUBLIC poselod_build TinyGLTF::TinyGLTF PRIVATE poselod_warnings)

add_library(poselod_procedural STATIC
  procedural/procedural_gltf.cpp
  procedural/procedural_rig.cpp)
target_include_directories(poselod_procedural PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(poselod_procedural PUBLIC poselod_build poselod_gltf PRIVATE poselod_warnings)

add_library(poselod_bake STATIC
  bake/bake_command.cpp
  bake/demo_command.cpp
  bake/pose_config.cpp
  bake/pose_setup.cpp
  bake/progress.cpp)
target_include_directories(poselod_bake PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(poselod_bake PUBLIC poselod_gltf poselod_procedural PRIVATE poselod_warnings TBB::tbb
  nlohmann_json::nlohmann_json)

add_executable(poselod bake/main.cpp)
target_compile_definitions(poselod PRIVATE POSELOD_VERSION="${PROJECT_VERSION}")
target_link_libraries(poselod PRIVATE poselod_bake poselod_warnings)

# SPDX-License-Identifier: MIT
# poselod_base: status, spans, asserts, small maths. poselod_build: the offline simplifier
# (uses oneTBB internally, never in public headers).
add_library(poselod_base STATIC
  src/base/affine.cpp
  src/base/assert.cpp
  src/base/status.cpp)
target_include_directories(poselod_base PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(poselod_base PRIVATE poselod_warnings)
target_compile_features(poselod_base PUBLIC cxx_std_17)
set_target_properties(poselod_base PROPERTIES POSITION_INDEPENDENT_CODE ON)

# poselod_playback: what an engine links to play levels back (no TBB, no allocation per call).
add_library(poselod_playback STATIC
  src/playback/crc32.cpp
  src/playback/lod_select.cpp
  src/playback/plod_decoder.cpp
  src/playback/progressive_mesh.cpp
  src/playback/progressive_mesh_storage.cpp)
target_link_libraries(poselod_playback PUBLIC poselod_base PRIVATE poselod_warnings)
set_target_properties(poselod_playback PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(poselod_build STATIC
  src/build/animation_clip.cpp
  src/build/collapse_engine.cpp
  src/build/influences.cpp
  src/build/plod_writer.cpp
  src/build/pose_model.cpp
  src/build/pose_sampler.cpp
  src/build/pose_set.cpp
  src/build/progressive_mesh_data.cpp
  src/build/quadric.cpp
  src/build/quadric_accumulate_job.cpp
  src/build/rig_tables.cpp
  src/build/simplify_job.cpp
  src/build/skeleton.cpp
  src/build/skinned_mesh.cpp
  src/build/skinning_poses.cpp
  src/build/welded_mesh.cpp)
target_include_directories(poselod_build PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/build)
target_link_libraries(poselod_build PUBLIC poselod_base poselod_playback PRIVATE poselod_warnings)
if(POSELOD_SERIAL)
  target_compile_definitions(poselod_build PRIVATE POSELOD_SERIAL=1)
else()
  target_link_libraries(poselod_build PRIVATE TBB::tbb)
endif()
set_target_properties(poselod_build PROPERTIES POSITION_INDEPENDENT_CODE ON)

# An engine-side example that links the playback library only.
add_executable(play_stream examples/play_stream.cpp)
target_link_libraries(play_stream PRIVATE poselod_playback poselod_warnings)

# SPDX-License-Identifier: MIT
# poselod_base: status, spans, asserts, small maths. poselod_offline: the offline simplifier
# (uses oneTBB internally, never in public headers).
add_library(poselod_base STATIC
  src/base/affine.cpp
  src/base/assert.cpp
  src/base/status.cpp)
target_include_directories(poselod_base PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(poselod_base PRIVATE $<BUILD_INTERFACE:poselod_warnings>)
target_compile_features(poselod_base PUBLIC cxx_std_17)
set_target_properties(poselod_base PROPERTIES POSITION_INDEPENDENT_CODE ON)

# poselod_playback: what an engine links to play levels back (no TBB, no allocation per call).
add_library(poselod_playback STATIC
  src/playback/crc32.cpp
  src/playback/lod_select.cpp
  src/playback/plod_codec.cpp
  src/playback/plod_decoder.cpp
  src/playback/progressive_mesh.cpp
  src/playback/progressive_mesh_storage.cpp)
# zstd: the stream's chunks are zstd frames (runtime/docs/plod_format.md; the choice measured in
# bench/RESULTS.md, "Stream size").
target_link_libraries(poselod_playback PUBLIC poselod_base PRIVATE zstd::libzstd_shared $<BUILD_INTERFACE:poselod_warnings>)
set_target_properties(poselod_playback PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The stream's dequantization rounds exactly as the JavaScript reader does: no fused multiply-add.
set_source_files_properties(src/playback/plod_codec.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

add_library(poselod_offline STATIC
  src/offline/animation_clip.cpp
  src/offline/character_budget_job.cpp
  src/offline/collapse_apply.cpp
  src/offline/collapse_candidates.cpp
  src/offline/collapse_engine.cpp
  src/offline/collapse_output.cpp
  src/offline/collapse_queue.cpp
  src/offline/collapse_record.cpp
  src/offline/collapse_validity.cpp
  src/offline/dsd_lanes.cpp
  src/offline/influences.cpp
  src/offline/plod_quantize.cpp
  src/offline/plod_writer.cpp
  src/offline/point_class.cpp
  src/offline/pose_model.cpp
  src/offline/pose_sampler.cpp
  src/offline/pose_set.cpp
  src/offline/progressive_mesh_data.cpp
  src/offline/quadric.cpp
  src/offline/quadric_accumulate_job.cpp
  src/offline/rig_tables.cpp
  src/offline/simplify_job.cpp
  src/offline/skeleton.cpp
  src/offline/skinned_mesh.cpp
  src/offline/skinning_poses.cpp
  src/offline/welded_mesh.cpp)
target_include_directories(poselod_offline PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/offline)
target_link_libraries(poselod_offline PUBLIC poselod_base poselod_playback
  PRIVATE zstd::libzstd_shared $<BUILD_INTERFACE:poselod_warnings> $<BUILD_INTERFACE:poselod_glm>)
if(POSELOD_AVX2_DISPATCH)
  target_compile_definitions(poselod_offline PRIVATE POSELOD_AVX2_DISPATCH=1)
endif()
if(POSELOD_SERIAL)
  target_compile_definitions(poselod_offline PRIVATE POSELOD_SERIAL=1)
else()
  target_link_libraries(poselod_offline PRIVATE TBB::tbb)
endif()
set_target_properties(poselod_offline PROPERTIES POSITION_INDEPENDENT_CODE ON)

# An engine-side example that links the playback library only.
add_executable(play_stream examples/play_stream.cpp)
target_link_libraries(play_stream PRIVATE poselod_playback poselod_warnings)

# The installed package: headers, the three libraries and a CMake config, so that an engine writes
#   find_package(poselod REQUIRED)                       # or: COMPONENTS playback
#   target_link_libraries(game PRIVATE poselod::playback) # or: poselod::offline, poselod::poselod
# poselod::playback (with poselod::base) needs nothing else; poselod::offline is the simplifier and
# needs oneTBB, which the config finds; poselod::poselod is both. Install components:
#   playback  base and playback headers, their libraries and the package config;
#   offline   the simplifier's headers and library (with playback, the whole library);
#   tools, viewer  the `poselod` command and its viewer page (tools/CMakeLists.txt).
# `cmake --install BUILD --component playback` installs what an engine needs to play streams, alone.
# tests/consumer builds a project against the whole package and against the playback component.
add_library(poselod_package INTERFACE)
target_link_libraries(poselod_package INTERFACE poselod_offline poselod_playback poselod_base)
set_target_properties(poselod_base PROPERTIES EXPORT_NAME base)
set_target_properties(poselod_playback PROPERTIES EXPORT_NAME playback)
set_target_properties(poselod_offline PROPERTIES EXPORT_NAME offline)
set_target_properties(poselod_package PROPERTIES EXPORT_NAME poselod)
foreach(t base playback offline)
  add_library(poselod::${t} ALIAS poselod_${t})
endforeach()
add_library(poselod::poselod ALIAS poselod_package)

include(CMakePackageConfigHelpers)
set(poselod_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/poselod)
install(DIRECTORY include/poselod/base include/poselod/playback DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/poselod
  COMPONENT playback)
install(FILES include/poselod/playback.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/poselod COMPONENT playback)
install(DIRECTORY include/poselod/offline DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/poselod COMPONENT offline)
install(TARGETS poselod_base poselod_playback EXPORT poselodPlaybackTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT playback)
install(TARGETS poselod_offline poselod_package EXPORT poselodOfflineTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT offline)
install(EXPORT poselodPlaybackTargets NAMESPACE poselod:: DESTINATION ${poselod_cmake_dir} COMPONENT playback)
install(EXPORT poselodOfflineTargets NAMESPACE poselod:: DESTINATION ${poselod_cmake_dir} COMPONENT offline)
configure_package_config_file(poselodConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/poselodConfig.cmake
  INSTALL_DESTINATION ${poselod_cmake_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/poselodConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/poselodConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/poselodConfigVersion.cmake
  DESTINATION ${poselod_cmake_dir} COMPONENT playback)
install(FILES docs/plod_format.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT playback)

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
target_link_libraries(poselod_base PRIVATE $<BUILD_INTERFACE:poselod_warnings>)
target_compile_features(poselod_base PUBLIC cxx_std_17)
set_target_properties(poselod_base PROPERTIES POSITION_INDEPENDENT_CODE ON)

# poselod_playback: what an engine links to play levels back (no TBB, no allocation per call).
add_library(poselod_playback STATIC
  src/playback/crc32.cpp
  src/playback/lod_select.cpp
  src/playback/plod_decoder.cpp
  src/playback/progressive_mesh.cpp
  src/playback/progressive_mesh_storage.cpp)
target_link_libraries(poselod_playback PUBLIC poselod_base PRIVATE $<BUILD_INTERFACE:poselod_warnings>)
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
target_link_libraries(poselod_build PUBLIC poselod_base poselod_playback PRIVATE $<BUILD_INTERFACE:poselod_warnings>)
if(POSELOD_SERIAL)
  target_compile_definitions(poselod_build PRIVATE POSELOD_SERIAL=1)
else()
  target_link_libraries(poselod_build PRIVATE TBB::tbb)
endif()
set_target_properties(poselod_build PROPERTIES POSITION_INDEPENDENT_CODE ON)

# An engine-side example that links the playback library only.
add_executable(play_stream examples/play_stream.cpp)
target_link_libraries(play_stream PRIVATE poselod_playback poselod_warnings)

# The installed package: headers, the three libraries and a CMake config, so that an engine writes
#   find_package(poselod REQUIRED)                      # or: COMPONENTS playback
#   target_link_libraries(game PRIVATE poselod::runtime) # or: poselod::playback
# poselod::playback (with poselod::base) needs nothing else; poselod::runtime is the simplifier as
# well and needs oneTBB, which the config finds. tests/consumer builds a project against it.
add_library(poselod_runtime INTERFACE)
target_link_libraries(poselod_runtime INTERFACE poselod_build poselod_playback poselod_base)
set_target_properties(poselod_base PROPERTIES EXPORT_NAME base)
set_target_properties(poselod_playback PROPERTIES EXPORT_NAME playback)
set_target_properties(poselod_build PROPERTIES EXPORT_NAME build)
set_target_properties(poselod_runtime PROPERTIES EXPORT_NAME runtime)
foreach(t base playback build runtime)
  add_library(poselod::${t} ALIAS poselod_${t})
endforeach()

include(CMakePackageConfigHelpers)
set(poselod_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/poselod)
install(DIRECTORY include/poselod DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS poselod_base poselod_playback EXPORT poselodPlaybackTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS poselod_build poselod_runtime EXPORT poselodRuntimeTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT poselodPlaybackTargets NAMESPACE poselod:: DESTINATION ${poselod_cmake_dir})
install(EXPORT poselodRuntimeTargets NAMESPACE poselod:: DESTINATION ${poselod_cmake_dir})
configure_package_config_file(poselodConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/poselodConfig.cmake
  INSTALL_DESTINATION ${poselod_cmake_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/poselodConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/poselodConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/poselodConfigVersion.cmake
  DESTINATION ${poselod_cmake_dir})
install(FILES docs/plod_format.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

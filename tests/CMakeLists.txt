# SPDX-License-Identifier: MIT
find_package(Catch2 REQUIRED)
include(Catch)

add_library(poselod_test_support STATIC support/gltf_edit.cpp support/progressive_support.cpp support/test_main.cpp
  support/test_support.cpp)
target_include_directories(poselod_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The test sources drive the library and the tools, which keep the build type's optimization; the
# tests themselves are compiled at -O1 outside Debug builds, which halves their compile time at -O3
# (they are most of the build) and changes nothing they check.
target_compile_options(poselod_test_support PUBLIC $<$<NOT:$<CONFIG:Debug>>:-O1>)
target_link_libraries(poselod_test_support PUBLIC Catch2::Catch2 poselod_offline poselod_procedural TinyGLTF::TinyGLTF PRIVATE poselod_warnings)
target_compile_definitions(poselod_test_support PUBLIC
  POSELOD_BIN="$<TARGET_FILE:poselod>"
  POSELOD_SHARED_MODELS="${CMAKE_SOURCE_DIR}/../shared/models"
  POSELOD_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp"
  POSELOD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# One executable per layer: the offline simplifier, the playback library, the tools.
add_executable(poselod_tests_offline
  offline/test_character_budget_job.cpp
  offline/test_dsd_lanes.cpp
  offline/test_influences.cpp
  offline/test_leg.cpp
  offline/test_pose_sampler.cpp
  offline/test_quadric.cpp
  offline/test_quadric_accumulate_job.cpp
  offline/test_rig_tables.cpp
  offline/test_simplify_job.cpp
  offline/test_skeleton.cpp
  offline/test_welded_mesh.cpp)
target_include_directories(poselod_tests_offline PRIVATE ${CMAKE_SOURCE_DIR}/runtime/src/offline)
target_link_libraries(poselod_tests_offline PRIVATE poselod_test_support poselod_warnings)
catch_discover_tests(poselod_tests_offline)

# The playback tests make their streams with the offline layer.
add_executable(poselod_tests_playback
  playback/test_decoder_misuse.cpp
  playback/test_lod_misuse.cpp
  playback/test_lod_select.cpp
  playback/test_playback_misuse.cpp
  playback/test_plod.cpp
  playback/test_progressive_mesh.cpp)
target_link_libraries(poselod_tests_playback PRIVATE poselod_test_support zstd::libzstd_shared poselod_warnings)
catch_discover_tests(poselod_tests_playback)

add_executable(poselod_tests_tools
  tools/bad_input_glb.cpp
  tools/test_bad_input_geometry.cpp
  tools/test_bad_input_matrix.cpp
  tools/test_bad_input_skins.cpp
  tools/test_bake.cpp
  tools/test_character_budget.cpp
  tools/test_character_parts.cpp
  tools/test_compressed_outputs.cpp
  tools/test_level_samples.cpp
  tools/test_batch.cpp
  tools/test_gltf_import.cpp
  tools/test_gltf_validator.cpp
  tools/test_gltf_roundtrip.cpp
  tools/test_level_errors.cpp
  tools/test_measure.cpp
  tools/test_pose_config.cpp
  tools/test_preview_command.cpp
  tools/test_procedural_rig.cpp
  tools/test_progressive_outputs.cpp
  tools/test_raycast_renderer.cpp
  tools/test_error_ceiling.cpp
  tools/test_join_pieces.cpp
  tools/test_shared_borders.cpp
  tools/test_shared_models.cpp
  tools/test_view_command.cpp
  tools/test_view_hostile_clients.cpp
  tools/test_viewer_page.cpp
  tools/view_client.cpp)
target_link_libraries(poselod_tests_tools PRIVATE poselod_test_support poselod_commands poselod_preview
  nlohmann_json::nlohmann_json meshoptimizer::meshoptimizer poselod_warnings)
add_dependencies(poselod_tests_tools poselod)
catch_discover_tests(poselod_tests_tools)

# Every public header compiles on its own.
file(GLOB_RECURSE POSELOD_PUBLIC_HEADERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/runtime/include/poselod/*.h)
set(header_sources)
foreach(header ${POSELOD_PUBLIC_HEADERS})
  file(RELATIVE_PATH rel ${CMAKE_SOURCE_DIR}/runtime/include ${header})
  string(MAKE_C_IDENTIFIER ${rel} id)
  set(src ${CMAKE_CURRENT_BINARY_DIR}/headers/${id}.cpp)
  file(GENERATE OUTPUT ${src} CONTENT "#include \"${rel}\"\n")
  list(APPEND header_sources ${src})
endforeach()
add_library(poselod_header_check OBJECT ${header_sources})
target_link_libraries(poselod_header_check PRIVATE poselod_base poselod_warnings)
add_test(NAME headers_compile_alone
  COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target poselod_header_check)
add_subdirectory(fuzz)

# The playback-only example plays a stream end to end.
add_test(NAME example_play_stream COMMAND play_stream ${CMAKE_CURRENT_BINARY_DIR}/fuzz/seeds/two_legs.plod 4096)
set_tests_properties(example_play_stream PROPERTIES FIXTURES_REQUIRED plod_seeds
  PASS_REGULAR_EXPRESSION "[0-9]+ of [0-9]+ splits in, drawing [0-9]+.*distance +1.0: [0-9]+ splits")
# ... and says what is missing from a stream cut short (plays what came, then exits 1).
add_test(NAME example_play_stream_truncated
  COMMAND sh -c "head -c 5000 '${CMAKE_CURRENT_BINARY_DIR}/fuzz/seeds/two_legs.plod' > '${CMAKE_CURRENT_BINARY_DIR}/two_legs_cut.plod' && exec '$<TARGET_FILE:play_stream>' '${CMAKE_CURRENT_BINARY_DIR}/two_legs_cut.plod' 4096; echo exit $?")
set_tests_properties(example_play_stream_truncated PROPERTIES FIXTURES_REQUIRED plod_seeds
  PASS_REGULAR_EXPRESSION "drawing [0-9]+.*the stream ended early: 5000 of [0-9]+ bytes.*splits")

# An engine-side project built against the installed package (cmake --install, find_package);
# not in sanitizer builds, whose libraries need the sanitizer runtime in the consumer too.
if(NOT POSELOD_SANITIZE)
add_test(NAME consumer_project
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/consumer
    ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${CMAKE_SOURCE_DIR}/runtime/examples/play_stream.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/fuzz/seeds/two_legs.plod)
set_tests_properties(consumer_project PROPERTIES FIXTURES_REQUIRED plod_seeds TIMEOUT 600
  PASS_REGULAR_EXPRESSION "the playback component alone builds and needs no oneTBB")
endif()

# The viewer page (tools/viewer) in headless Chromium driven by Playwright, on the demo's outputs
# served by `poselod view`; not in sanitizer builds (the demo there takes minutes; the server's own
# tests run in them).
if(NOT POSELOD_SANITIZE)
add_test(NAME viewer_browser
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/viewer/run_browser_test.sh $<TARGET_FILE:poselod> ${CMAKE_CURRENT_BINARY_DIR}/viewer
    ${CMAKE_SOURCE_DIR}/../shared/models ${CMAKE_CURRENT_BINARY_DIR}/fuzz/gltf_seeds/leg_morph.glb)
set_tests_properties(viewer_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 FIXTURES_REQUIRED gltf_seeds)
endif()

# The viewer's JavaScript stream reader agrees with the C++ decoder on corrupted streams whose
# checksums are valid, and throws nothing but PlodError.
add_test(NAME viewer_js_reader_agrees_on_corrupt_streams
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/viewer/run_mutants_check.sh $<TARGET_FILE:make_plod_mutants>
    ${CMAKE_CURRENT_BINARY_DIR}/fuzz/seeds_raw ${CMAKE_CURRENT_BINARY_DIR}/plod_mutants)
set_tests_properties(viewer_js_reader_agrees_on_corrupt_streams PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
  FIXTURES_REQUIRED plod_seeds)

# A compressed LOD chain loads in Babylon.js as the plain one does (tests/loaders).
add_test(NAME babylon_loads_compressed_chain
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/loaders/run_babylon_test.sh $<TARGET_FILE:poselod> ${CMAKE_CURRENT_BINARY_DIR}/babylon
    ${CMAKE_CURRENT_BINARY_DIR}/fuzz/gltf_seeds/figure.glb)
set_tests_properties(babylon_loads_compressed_chain PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 FIXTURES_REQUIRED gltf_seeds)

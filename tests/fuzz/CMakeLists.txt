# SPDX-License-Identifier: MIT
# Fuzzing with libFuzzer. The fuzzers are always built by clang (the rest of the project may use
# any compiler), with the address and undefined-behaviour sanitizers, straight from the sources
# they exercise; the seed generators are ordinary project programs. Tests (label `fuzz`):
#  - fuzz_plod_seeds / fuzz_gltf_seeds write the seed corpora (fixtures plod_seeds, gltf_seeds);
#  - fuzz_plod_decoder (PlodDecoder, the playback library) and fuzz_gltf_import (tinygltf's parser,
#    the project's whole import path and the export of what it imported) each fuzz a fresh copy of their corpus for a bounded time
#    and fail on any crash. They report SKIPPED when no clang with the fuzzer runtime
#    (libclang-rt-dev) was found, or when POSELOD_FUZZ_CLANGXX is set to OFF.
#  POSELOD_FUZZ_SECONDS sets how long each runs in the suite (default 45).

add_executable(make_plod_seeds make_plod_seeds.cpp)
target_link_libraries(make_plod_seeds PRIVATE poselod_offline poselod_procedural zstd::libzstd_shared poselod_warnings)
add_executable(make_plod_mutants make_plod_mutants.cpp)
target_link_libraries(make_plod_mutants PRIVATE poselod_playback zstd::libzstd_shared poselod_warnings)
add_executable(make_gltf_seeds make_gltf_seeds.cpp)
target_link_libraries(make_gltf_seeds PRIVATE poselod_gltf poselod_procedural poselod_warnings)

set(POSELOD_FUZZ_SECONDS 45 CACHE STRING "Seconds each fuzzer runs in the test suite")
set(fuzz_seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds)
set(fuzz_raw_seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds_raw)
set(gltf_seeds ${CMAKE_CURRENT_BINARY_DIR}/gltf_seeds)
add_test(NAME fuzz_plod_seeds COMMAND make_plod_seeds ${fuzz_seeds} ${fuzz_raw_seeds})
set_tests_properties(fuzz_plod_seeds PROPERTIES FIXTURES_SETUP plod_seeds LABELS fuzz)
add_test(NAME fuzz_gltf_seeds COMMAND make_gltf_seeds ${gltf_seeds})
set_tests_properties(fuzz_gltf_seeds PROPERTIES FIXTURES_SETUP gltf_seeds LABELS fuzz)

find_program(POSELOD_FUZZ_CLANGXX NAMES clang++ clang++-19 clang++-18 clang++-17 clang++-16 clang++-15 clang++-14
  DOC "clang++ that builds the libFuzzer targets")
set(fuzz_flags -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
  -fno-omit-frame-pointer)
set(fuzz_skip "")
if(NOT POSELOD_FUZZ_CLANGXX)
  set(fuzz_skip "no clang++ (POSELOD_FUZZ_CLANGXX is '${POSELOD_FUZZ_CLANGXX}'; install clang and libclang-rt-dev)")
else()
  # The fuzzer and sanitizer runtimes are a separate package: check that a fuzzer links.
  set(probe_dir ${CMAKE_CURRENT_BINARY_DIR}/probe)
  file(WRITE ${probe_dir}/probe.cpp
    "#include <cstddef>\n#include <cstdint>\n"
    "extern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }\n")
  execute_process(COMMAND ${POSELOD_FUZZ_CLANGXX} ${fuzz_flags} ${probe_dir}/probe.cpp -o ${probe_dir}/probe
    RESULT_VARIABLE probe_result OUTPUT_VARIABLE probe_output ERROR_VARIABLE probe_output)
  if(NOT probe_result EQUAL 0)
    string(REGEX REPLACE "\n.*" "" probe_output "${probe_output}")
    set(fuzz_skip "${POSELOD_FUZZ_CLANGXX} cannot link a fuzzer (install libclang-rt-dev): ${probe_output}")
  endif()
endif()

if(fuzz_skip)
  message(STATUS "poselod fuzzing: not built, ${fuzz_skip}")
  foreach(name fuzz_plod_decoder fuzz_gltf_import)
    add_test(NAME ${name} COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh --skip "${fuzz_skip}")
  endforeach()
else()
  message(STATUS "poselod fuzzing: built with ${POSELOD_FUZZ_CLANGXX}")
  # Each source is compiled once, as its own object (so the build runs them in parallel and both
  # fuzzers share the playback objects), then linked into:
  #  - fuzz_plod_decoder: the PlodDecoder fuzzer over the whole playback library;
  #  - fuzz_gltf_import: tinygltf's implementation, the glTF readers, the bake's memory estimate
  #    and the offline library (meshes, skeletons, clips, welding), all instrumented.
  file(GLOB base_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/runtime/src/base/*.cpp)
  file(GLOB build_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/runtime/src/offline/*.cpp)
  file(GLOB playback_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/runtime/src/playback/*.cpp)
  set(plod_sources ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_plod_decoder.cpp ${playback_sources})
  set(gltf_sources ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_gltf_import.cpp ${CMAKE_CURRENT_SOURCE_DIR}/tinygltf_impl.cpp
    ${CMAKE_SOURCE_DIR}/tools/gltf/gltf_accessors.cpp ${CMAKE_SOURCE_DIR}/tools/gltf/gltf_import.cpp
    ${CMAKE_SOURCE_DIR}/tools/gltf/gltf_export.cpp ${CMAKE_SOURCE_DIR}/tools/gltf/gltf_compress.cpp ${CMAKE_SOURCE_DIR}/tools/gltf/gltf_quantize.cpp
    ${CMAKE_SOURCE_DIR}/tools/gltf/gltf_io.cpp ${CMAKE_SOURCE_DIR}/tools/gltf/gltf_read_mesh.cpp
    ${CMAKE_SOURCE_DIR}/tools/files/staged_files.cpp
    ${CMAKE_SOURCE_DIR}/tools/bake/memory_budget.cpp
    ${base_sources} ${build_sources} ${playback_sources})
  # Any header change rebuilds every fuzzer object (a simple, conservative dependency).
  file(GLOB fuzz_headers CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/runtime/include/poselod/*/*.h
    ${CMAKE_SOURCE_DIR}/runtime/src/offline/*.h ${CMAKE_SOURCE_DIR}/runtime/src/offline/internal/*.h
    ${CMAKE_SOURCE_DIR}/runtime/src/playback/*.h ${CMAKE_SOURCE_DIR}/tools/gltf/*.h
    ${CMAKE_SOURCE_DIR}/tools/bake/*.h ${CMAKE_SOURCE_DIR}/tools/cli/*.h
    ${CMAKE_SOURCE_DIR}/tools/files/*.h)
  set(fuzz_compile_flags ${fuzz_flags} -DPOSELOD_ENABLE_ASSERTS=1 -DTINYGLTF_NO_STB_IMAGE
    -DTINYGLTF_NO_STB_IMAGE_WRITE -Wno-pass-failed -I${CMAKE_SOURCE_DIR}/runtime/include
    -I${CMAKE_SOURCE_DIR}/runtime/src/offline -I${CMAKE_SOURCE_DIR}/tools)
  set(fuzz_object_dir ${CMAKE_CURRENT_BINARY_DIR}/objects)
  file(MAKE_DIRECTORY ${fuzz_object_dir})
  set(plod_objects)
  set(gltf_objects)
  list(APPEND all_fuzz_sources ${gltf_sources} ${plod_sources})
  list(REMOVE_DUPLICATES all_fuzz_sources)
  foreach(src ${all_fuzz_sources})
    file(RELATIVE_PATH rel ${CMAKE_SOURCE_DIR} ${src})
    string(MAKE_C_IDENTIFIER ${rel} id)
    set(obj ${fuzz_object_dir}/${id}.o)
    add_custom_command(OUTPUT ${obj}
      COMMAND ${POSELOD_FUZZ_CLANGXX} ${fuzz_compile_flags} -c ${src} -o ${obj}
      DEPENDS ${src} ${fuzz_headers} ${CMAKE_CURRENT_SOURCE_DIR}/plod_raw_form.h ${CMAKE_CURRENT_LIST_FILE}
      COMMENT "Compiling ${rel} for the fuzzers"
      VERBATIM)
    if(src IN_LIST plod_sources)
      list(APPEND plod_objects ${obj})
    endif()
    if(src IN_LIST gltf_sources)
      list(APPEND gltf_objects ${obj})
    endif()
  endforeach()
  set(plod_fuzzer ${CMAKE_BINARY_DIR}/bin/fuzz_plod_decoder)
  add_custom_command(OUTPUT ${plod_fuzzer}
    COMMAND ${POSELOD_FUZZ_CLANGXX} ${fuzz_flags} ${plod_objects} -lzstd -o ${plod_fuzzer}
    DEPENDS ${plod_objects}
    COMMENT "Linking the PlodDecoder fuzzer with ${POSELOD_FUZZ_CLANGXX}"
    VERBATIM)
  set(gltf_fuzzer ${CMAKE_BINARY_DIR}/bin/fuzz_gltf_import)
  add_custom_command(OUTPUT ${gltf_fuzzer}
    COMMAND ${POSELOD_FUZZ_CLANGXX} ${fuzz_flags} ${gltf_objects} -ltbb -lzstd -lmeshoptimizer -o ${gltf_fuzzer}
    DEPENDS ${gltf_objects}
    COMMENT "Linking the glTF import fuzzer with ${POSELOD_FUZZ_CLANGXX}"
    VERBATIM)
  add_custom_target(fuzzers ALL DEPENDS ${plod_fuzzer} ${gltf_fuzzer})
  # Inputs that once crashed a fuzzer go to tests/fuzz/regressions/<fuzzer>/ and stay in its corpus.
  add_test(NAME fuzz_plod_decoder
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${plod_fuzzer} ${CMAKE_CURRENT_BINARY_DIR}/work_plod ${fuzz_raw_seeds}
      ${CMAKE_CURRENT_SOURCE_DIR}/regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/plod
      -- -max_total_time=${POSELOD_FUZZ_SECONDS} -rss_limit_mb=2048 -timeout=10)
  add_test(NAME fuzz_gltf_import
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${gltf_fuzzer} ${CMAKE_CURRENT_BINARY_DIR}/work_gltf ${gltf_seeds}
      ${CMAKE_CURRENT_SOURCE_DIR}/regressions/gltf
      -- -max_total_time=${POSELOD_FUZZ_SECONDS} -rss_limit_mb=2048 -timeout=10 -max_len=131072)
endif()
set_tests_properties(fuzz_plod_decoder PROPERTIES FIXTURES_REQUIRED plod_seeds LABELS fuzz SKIP_RETURN_CODE 77
  TIMEOUT 300)
set_tests_properties(fuzz_gltf_import PROPERTIES FIXTURES_REQUIRED gltf_seeds LABELS fuzz SKIP_RETURN_CODE 77
  TIMEOUT 300)

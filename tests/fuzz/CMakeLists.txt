# SPDX-License-Identifier: MIT
# Fuzzing PlodDecoder with libFuzzer. The fuzzer is always built by clang (the rest of the project
# may use any compiler), with the address and undefined-behaviour sanitizers, straight from the
# playback sources; the seed generator is an ordinary project program. Tests (label `fuzz`):
#  - fuzz_plod_seeds writes the seed corpus (fixture plod_seeds);
#  - fuzz_plod_decoder fuzzes a fresh copy of it for a bounded time and fails on any crash. It
#    reports SKIPPED when no clang with the fuzzer runtime (libclang-rt-dev) was found, or when
#    POSELOD_FUZZ_CLANGXX is set to OFF.

add_executable(make_plod_seeds make_plod_seeds.cpp)
target_link_libraries(make_plod_seeds PRIVATE poselod_build poselod_procedural poselod_warnings)

set(fuzz_seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds)
set(fuzz_work ${CMAKE_CURRENT_BINARY_DIR}/work)
add_test(NAME fuzz_plod_seeds COMMAND make_plod_seeds ${fuzz_seeds})
set_tests_properties(fuzz_plod_seeds PROPERTIES FIXTURES_SETUP plod_seeds LABELS fuzz)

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
  add_test(NAME fuzz_plod_decoder COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh --skip "${fuzz_skip}")
else()
  message(STATUS "poselod fuzzing: built with ${POSELOD_FUZZ_CLANGXX}")
  set(fuzzer ${CMAKE_BINARY_DIR}/bin/fuzz_plod_decoder)
  # The whole playback library, built again with the fuzzer's instrumentation.
  file(GLOB playback_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/runtime/src/playback/*.cpp)
  set(fuzz_sources ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_plod_decoder.cpp ${playback_sources})
  file(GLOB fuzz_headers CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/runtime/include/poselod/base/*.h
    ${CMAKE_SOURCE_DIR}/runtime/include/poselod/playback/*.h)
  add_custom_command(OUTPUT ${fuzzer}
    COMMAND ${POSELOD_FUZZ_CLANGXX} ${fuzz_flags} -DPOSELOD_ENABLE_ASSERTS=1 -I${CMAKE_SOURCE_DIR}/runtime/include
      ${fuzz_sources} -o ${fuzzer}
    DEPENDS ${fuzz_sources} ${fuzz_headers} ${CMAKE_CURRENT_LIST_FILE}
    COMMENT "Building the PlodDecoder fuzzer with ${POSELOD_FUZZ_CLANGXX}"
    VERBATIM)
  add_custom_target(fuzz_plod_decoder_bin ALL DEPENDS ${fuzzer})
  # Inputs that once crashed the fuzzer go to tests/fuzz/regressions/ (when there are any).
  add_test(NAME fuzz_plod_decoder
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${fuzzer} ${fuzz_work} ${fuzz_seeds}
      ${CMAKE_CURRENT_SOURCE_DIR}/regressions -- -max_total_time=45 -rss_limit_mb=2048 -timeout=10)
endif()
set_tests_properties(fuzz_plod_decoder PROPERTIES FIXTURES_REQUIRED plod_seeds LABELS fuzz SKIP_RETURN_CODE 77
  TIMEOUT 180)

# SPDX-License-Identifier: MIT
# Benchmarks: fixed inputs, warm-up, median of N runs. Never run as tests.
add_executable(bench_bake bench_bake.cpp)
target_link_libraries(bench_bake PRIVATE poselod_offline poselod_procedural TBB::tbb poselod_warnings)

add_executable(bench_quality bench_quality.cpp quality_cases.cpp quality_report.cpp meshopt_baseline.cpp)
target_include_directories(bench_quality PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bench_quality PRIVATE poselod_commands meshoptimizer::meshoptimizer nlohmann_json::nlohmann_json
                      poselod_warnings)

add_executable(bench_playback bench_playback.cpp)
target_link_libraries(bench_playback PRIVATE poselod_offline poselod_procedural TBB::tbb poselod_warnings)

# Bake cost against meshopt_simplify at rising sizes (bench/RESULTS.md, "Performance").
add_executable(bench_scale bench_scale.cpp quality_cases.cpp meshopt_baseline.cpp)
target_include_directories(bench_scale PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bench_scale PRIVATE poselod_commands meshoptimizer::meshoptimizer nlohmann_json::nlohmann_json
                      TBB::tbb poselod_warnings)
target_compile_definitions(bench_scale PRIVATE POSELOD_BUILD_TYPE="${CMAKE_BUILD_TYPE}")

# What the stream's bytes go to and what quantizing and entropy coding would save
# (bench/RESULTS.md, "Stream size"): zstd and meshoptimizer's codecs on the same arrays.
add_executable(bench_stream_size bench_stream_size.cpp quality_cases.cpp meshopt_baseline.cpp)
target_include_directories(bench_stream_size PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bench_stream_size PRIVATE poselod_commands meshoptimizer::meshoptimizer zstd::libzstd_shared
                      nlohmann_json::nlohmann_json poselod_warnings)

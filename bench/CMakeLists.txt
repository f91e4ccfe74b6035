# SPDX-License-Identifier: MIT
# Benchmarks: fixed inputs, warm-up, median of N runs. Never run as tests.
add_executable(bench_bake bench_bake.cpp)
target_link_libraries(bench_bake PRIVATE poselod_build poselod_procedural TBB::tbb poselod_warnings)

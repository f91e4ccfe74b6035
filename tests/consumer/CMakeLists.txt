# SPDX-License-Identifier: MIT
# A tiny engine-side project built against an installed poselod (tests/consumer/run_consumer.sh):
#   simplify_grid  links poselod::poselod (the whole library): simplifies a grid with SimplifyJob and checks the result;
#   play_stream    the repository's runtime/examples/play_stream.cpp, linked to poselod::playback only.
# With -DPLAYBACK_ONLY=ON it asks for the playback component alone and builds play_stream only
# (run_consumer.sh runs that build against an install of the playback component alone, with oneTBB
# hidden, to show it needs nothing else).
cmake_minimum_required(VERSION 3.16)
project(poselod_consumer LANGUAGES CXX)
option(PLAYBACK_ONLY "Find and link the playback component only" OFF)
set(POSELOD_EXAMPLE "" CACHE FILEPATH "runtime/examples/play_stream.cpp of the poselod sources")

if(PLAYBACK_ONLY)
  find_package(poselod 0.1 REQUIRED COMPONENTS playback)
else()
  find_package(poselod 0.1 REQUIRED)
  add_executable(simplify_grid simplify_grid.cpp)
  target_link_libraries(simplify_grid PRIVATE poselod::poselod)
endif()
add_executable(play_stream ${POSELOD_EXAMPLE})
target_link_libraries(play_stream PRIVATE poselod::playback)

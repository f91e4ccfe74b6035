# SPDX-License-Identifier: MIT
# glTF reading and writing (tinygltf), the procedural test characters, and the `poselod` command.
find_package(embree 3 REQUIRED)

# Outputs that appear whole or not at all (temporary file, flush, rename), for every command.
add_library(poselod_files STATIC files/staged_files.cpp)
target_include_directories(poselod_files PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(poselod_files PRIVATE poselod_warnings)

add_library(poselod_gltf STATIC
  gltf/gltf_accessors.cpp
  gltf/gltf_compress.cpp
  gltf/gltf_quantize.cpp
  gltf/gltf_export.cpp
  gltf/gltf_import.cpp
  gltf/gltf_io.cpp
  gltf/gltf_read_mesh.cpp)
target_include_directories(poselod_gltf PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(poselod_gltf PUBLIC poselod_offline poselod_files TinyGLTF::TinyGLTF
  PRIVATE nlohmann_json::nlohmann_json meshoptimizer::meshoptimizer poselod_warnings)

add_library(poselod_procedural STATIC
  procedural/character_parts.cpp
  procedural/figure_clips.cpp
  procedural/figure_shape.cpp
  procedural/implicit_surface.cpp
  procedural/piece_split.cpp
  procedural/procedural_gltf.cpp
  procedural/procedural_rig.cpp
  procedural/rig_building.cpp
  procedural/surface_mesher.cpp)
target_include_directories(poselod_procedural PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(poselod_procedural PUBLIC poselod_offline poselod_gltf poselod_glm PRIVATE poselod_warnings)

# What every command shares: the command line (CLI11: options declared once give the parser, the
# --help and the usage errors), output-file checks, progress lines.
add_library(poselod_cli STATIC
  cli/cli_args.cpp
  cli/command_line.cpp
  cli/help_formatter.cpp
  cli/progress.cpp
  cli/value_rules.cpp)
target_include_directories(poselod_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(poselod_cli PUBLIC poselod_files CLI11::CLI11 PRIVATE poselod_warnings)

# The pose distribution of a bake or a measurement: pose configs and pose sources.
add_library(poselod_poses STATIC
  poses/pose_config.cpp
  poses/pose_setup.cpp)
target_include_directories(poselod_poses PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(poselod_poses PUBLIC poselod_gltf poselod_procedural PRIVATE poselod_warnings TBB::tbb
  nlohmann_json::nlohmann_json)


# Ray-cast preview pictures (Embree 3, stb_image_write) for visual checks and figures.
add_library(poselod_preview STATIC
  preview/embree_scene.cpp
  preview/face_colors.cpp
  preview/panel_camera.cpp
  preview/png_file.cpp
  preview/raycast_renderer.cpp
  preview/text_overlay.cpp)
target_include_directories(poselod_preview PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(poselod_preview PRIVATE embree TBB::tbb poselod_files poselod_glm poselod_warnings)

# Pose-aware Metro: posed scenes, test poses, retargeting, Embree closest-point distances.
add_library(poselod_measure STATIC
  measure/level_errors.cpp
  measure/pose_aware_metro.cpp
  measure/posed_scene.cpp
  measure/retarget.cpp
  measure/surface_distance.cpp
  measure/test_poses.cpp)
target_include_directories(poselod_measure PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(poselod_measure PUBLIC poselod_gltf poselod_poses PRIVATE embree TBB::tbb poselod_warnings)

# The commands behind `poselod`, and the executable.
add_library(poselod_commands STATIC
  bake/bake_cli.cpp
  bake/bake_command.cpp
  bake/batch_command.cpp
  bake/character_budget.cpp
  bake/join_pieces.cpp
  bake/memory_budget.cpp
  bake/level_samples.cpp
  bake/shared_borders.cpp
  bake/small_pieces.cpp
  bake/stream_export.cpp
  demo/demo_cli.cpp
  demo/demo_command.cpp
  inspect/inspect_command.cpp
  measure/measure_command.cpp
  preview/preview_command.cpp
  view/http_request.cpp
  view/http_server.cpp
  view/served_files.cpp
  view/view_command.cpp)
find_package(Threads REQUIRED)
target_link_libraries(poselod_commands PUBLIC poselod_cli poselod_poses poselod_measure poselod_preview poselod_procedural
  PRIVATE TBB::tbb nlohmann_json::nlohmann_json Threads::Threads zstd::libzstd_shared poselod_warnings)
# `poselod view` falls back to the viewer page in the source tree.
target_compile_definitions(poselod_commands PRIVATE POSELOD_VIEWER_SOURCE_DIR="${PROJECT_SOURCE_DIR}/tools/viewer")

add_executable(poselod cli/main.cpp)
target_compile_definitions(poselod PRIVATE POSELOD_VERSION="${PROJECT_VERSION}")
target_link_libraries(poselod PRIVATE poselod_commands CLI11::CLI11 poselod_warnings)
install(TARGETS poselod RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT tools)
# The viewer page next to the command (component viewer; `poselod view` looks in
# ../share/poselod/viewer), with three.js's module builds and examples/jsm and fzstd's module (the
# stream's zstd decoder) when `npm ci --prefix tools/viewer` has been run (else the installed `poselod view` says so and names the command).
set(viewer_dir ${CMAKE_INSTALL_DATADIR}/poselod/viewer)
install(FILES viewer/index.html viewer/viewer.css viewer/package.json viewer/package-lock.json DESTINATION ${viewer_dir}
  COMPONENT viewer)
install(DIRECTORY viewer/src DESTINATION ${viewer_dir} COMPONENT viewer)
install(CODE "
  set(three \"${CMAKE_CURRENT_SOURCE_DIR}/viewer/node_modules/three\")
  if(EXISTS \"\${three}/build/three.module.js\")
    set(dest \"\${CMAKE_INSTALL_PREFIX}/${viewer_dir}/node_modules/three\")
    file(INSTALL \"\${three}/build\" \"\${three}/package.json\" \"\${three}/LICENSE\" DESTINATION \"\${dest}\")
    file(INSTALL \"\${three}/examples/jsm\" DESTINATION \"\${dest}/examples\")
  else()
    message(STATUS \"viewer: three.js is not installed (npm ci --prefix tools/viewer); the viewer page is installed without it\")
  endif()
  set(fzstd \"${CMAKE_CURRENT_SOURCE_DIR}/viewer/node_modules/fzstd\")
  if(EXISTS \"\${fzstd}/esm/index.mjs\")
    file(INSTALL \"\${fzstd}/esm\" \"\${fzstd}/package.json\" \"\${fzstd}/LICENSE\"
         DESTINATION \"\${CMAKE_INSTALL_PREFIX}/${viewer_dir}/node_modules/fzstd\")
  endif()" COMPONENT viewer)

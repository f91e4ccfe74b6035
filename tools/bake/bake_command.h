// SPDX-License-Identifier: MIT
#pragma once

// `poselod bake IN -o OUT`: load a glTF, choose and sample the pose distribution, simplify every
// triangle mesh of the default scene (skinned meshes with the chosen method, static meshes with
// the bind pose), write the glTF with skins, animations, materials and textures kept, and
// optionally a JSON report. With --stream, also the progressive stream (.plod); with --lods, the
// glTF is a LOD chain (MSFT_lod) instead of one level. Nothing is written unless the whole bake
// succeeds: all outputs are staged and renamed into place together.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "poses/pose_setup.h"
#include "poselod/offline/plod_quantize.h"
#include "poselod/offline/simplify_job.h"

namespace poselod {

// The default error ceiling: a fraction of the character's bind-pose bounding-box diagonal (world
// units) that the bake's own error estimate may not exceed; high enough that every one-piece
// character of the bench reaches 3% of its triangles with its results unchanged, and it stops a
// mesh whose unsimplifiable part would make it collapse everything else. The estimate counts a
// thin limb collapsing along itself as cheap, so limbs can still merge under it (bench/RESULTS.md,
// "Error ceiling").
constexpr double kDefaultMaxErrorRelative = 0.03;

struct BakeOptions {
  std::string input, output, report;
  // The targets are the character's: the triangles go where the pose-aware error is lowest over
  // all its meshes (character_budget.h), unless per_mesh gives each mesh its own share.
  double ratio = 0.5;           // target triangles / input triangles
  size_t triangles = 0;         // absolute target for the whole file (0: use ratio)
  // The error ceiling (character_budget.h): --max-error in world units (model units with
  // per_mesh; infinity lifts every ceiling), else --max-error-relative times the character's
  // bind-pose diagonal, else by default kDefaultMaxErrorRelative of it (not with per_mesh).
  double max_error = std::numeric_limits<double>::quiet_NaN();           // NaN: not given
  double max_error_relative = std::numeric_limits<double>::quiet_NaN();  // NaN: not given
  bool per_mesh = false;        // each mesh simplified on its own to `ratio` of its triangles
  bool keep_pieces = false;     // never leave a small closed piece out (small_pieces.h)
  // The default is the method that measured best on held-out motion (bench/RESULTS.md): per-pose
  // quadrics costed at the new vertex skinned into every pose. kPose is 3-5x faster to collapse.
  Method method = Method::kDsd;
  Placement placement = Placement::kOptimal;
  PoseSetupOptions poses;
  std::string pose_config;
  uint32_t influence_cap = 0;   // 0: 4, or 8 when the mesh has JOINTS_1
  bool pose_flip_check = true;
  uint32_t flip_check_poses = 8;
  float border_weight = 1.0f;
  float regularize = 0.0f;      // point-quadric regularization weight (simplify_job.h)
  float fold_weight = 1.0f;     // fold constraint weight (simplify_job.h)
  float pose_norm = 2.0f;       // dsd: power mean over poses of each collapse's errors (simplify_job.h)
  // Progressive output. Either makes the collapses go on to a small base mesh and measures each
  // mesh's pose-aware level error table (measure/level_errors.h).
  std::string stream;               // also write the .plod stream here
  std::vector<double> lods;         // write OUTPUT as a glTF LOD chain with these ratios (decreasing)
  float lod_pixels = 1.0f;          // screen error the MSFT_screencoverage values allow
  float lod_viewport = 1080.0f;     // viewport height (pixels) those values assume
  uint32_t level_error_levels = 24; // levels measured for the error table
  uint32_t level_error_poses = 8;   // of the sampled poses, used to measure them
  uint32_t stream_chunk_bytes = 64 * 1024;
  PlodQuantization stream_quantization;
  bool quantize = false;  // the glTF output's vertex data with KHR_mesh_quantization (gltf_compress.h)
  bool compress = false;  // ... and its buffer views with EXT_meshopt_compression  // bits of the stream's positions, normals, other attributes, weights
  int threads = 0;              // 0: all hardware threads
  uint64_t max_memory = 0;      // refuse bakes estimated above this many bytes; 0: default_memory_limit()
  std::string batch;            // --batch LIST.txt or DIR (batch_command.h); output, stream, report are folders
  bool quiet = false;
};

// `poselod bake ...`: parses the command line after "bake" (bake_cli.cpp) and runs the bake or
// the batch; the exit code.
int bake_main(const std::vector<std::string>& args);

// Returns the process exit code: 0 on success (also when a target was not reached, which is
// reported), 1 when the input is bad or the bake failed: the one-line reason goes to `failure`
// when given, else to stderr as "poselod: error: ...". Nothing is written unless it succeeds.
// The outputs are checked first (check_bake_outputs), before the input is loaded.
int run_bake(const BakeOptions& options, std::string* failure = nullptr);

// The checks of the files a bake writes (cli_args.h check_outputs): -o ends in .glb or .gltf,
// --stream in .plod; none of them (nor --report, unless "-") is the input or the pose config, or
// the same file as another; each one's folder exists and takes new files. False with a one-line
// message in `error`.
bool check_bake_outputs(const BakeOptions& options, std::string* error);

}  // namespace poselod

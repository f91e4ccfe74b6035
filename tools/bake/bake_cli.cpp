// SPDX-License-Identifier: MIT
// `poselod bake` options: help text and parsing into BakeOptions.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "bake_command.h"
#include "batch_command.h"
#include "cli/cli_args.h"
#include "memory_budget.h"

namespace poselod {
namespace {

const char* kBakeHelp =
    "usage: poselod bake IN.glb -o OUT.glb [options]      (or -i IN.glb, as gltfpack)\n"
    "       poselod bake --batch LIST.txt|DIR -o OUTDIR [options]\n"
    "\n"
    "files (checked before the input is loaded; none may be the input):\n"
    "  -o, --output OUT.glb   the simplified glTF: .glb (binary) or .gltf (JSON, buffer embedded)\n"
    "  -i, --input IN.glb     the input, as gltfpack's -i (or give it as the first argument)\n"
    "target (per mesh; the first limit reached stops):\n"
    "  --ratio R, -si R       keep R of the triangles, 0 < R <= 1                 [0.5]\n"
    "  --triangles N          keep about N triangles in the whole file (overrides --ratio)\n"
    "  --max-error E          stop before a collapse whose error exceeds E (model units)  [none]\n"
    "method:\n"
    "  --method dsd|pose|static   dsd: per-pose quadrics, each collapse costed at the new vertex\n"
    "                         skinned into every pose (Mohr & Gleicher 2003; measured best, see\n"
    "                         bench/RESULTS.md); pose: one pose-independent quadric per vertex\n"
    "                         (DeCoro & Rusinkiewicz 2005), 3-5x faster; static: bind pose only  [dsd]\n"
    "  --placement optimal|subset optimal: solve for the new vertex; subset: keep an endpoint\n"
    "                         untouched (half-edge collapse)                      [optimal]\n"
    "poses:\n"
    "  --poses N              poses to integrate over                             [32]\n"
    "  --seed S               random seed                                         [1]\n"
    "  --sampler lhs|stratified|random   lhs: Latin hypercube; stratified: the paper's recursive\n"
    "                         stratified sampling                                 [lhs]\n"
    "  --pose-source auto|clips|fitted|table|mixed   where poses come from (see README)  [auto]\n"
    "  --clips all|none|NAME,NAME   clips that feed the distribution              [all]\n"
    "  --clip-fraction F      share of clip frames in a mixed pose set            [0.5]\n"
    "  --pose-config FILE     JSON joint patterns -> distributions (format in README)\n"
    "  --bind-weight W        weight of the bind pose in the integral, 0 <= W < 1 [0]\n"
    "validity:\n"
    "  --influences N         influence cap per vertex                  [4, or 8 with JOINTS_1]\n"
    "  --pose-flip-check on|off   reject collapses that flip a face in sampled poses  [on]\n"
    "  --flip-check-poses N   sampled poses used by the flip check                [8]\n"
    "  --border-weight W      weight of open-border constraint planes             [1]\n"
    "  --fold-weight W        constraint planes along folded edges, so thin sheets and shells keep\n"
    "                         their rims; 0 = plain QSlim                         [1]\n"
    "  --regularize W         point quadric at each vertex, W x its area weight (meshoptimizer\n"
    "                         1.x uses 0.1); keeps thin parts, evens out triangles     [0]\n"
    "levels (progressive mesh):\n"
    "  --stream OUT.plod      also write the progressive stream: base mesh, vertex splits in\n"
    "                         checksummed chunks and the measured level errors (runtime/docs/plod_format.md)\n"
    "  --lods R,R,...         write OUT.glb as a glTF LOD chain: the original meshes plus one\n"
    "                         level per ratio (decreasing, each in (0, 1)), linked by MSFT_lod\n"
    "                         with MSFT_screencoverage from the measured errors; --ratio is unused\n"
    "  --lod-pixels P         screen error (pixels) the coverage values allow      [1]\n"
    "  --lod-viewport H       viewport height (pixels) they assume                 [1080]\n"
    "  --level-errors N       levels measured for the error table (log-uniform)    [24]\n"
    "  --level-error-poses N  sampled poses the error table is measured in        [8]\n"
    "  --stream-chunk BYTES   target size of a refinement chunk                    [65536]\n"
    "run:\n"
    "  --threads N            worker threads, 0 = all                             [0]\n"
    "  --max-memory SIZE      refuse, before allocating, a bake estimated to need more memory\n"
    "                         (bytes, or with K, M, G: 512M, 4G)      [90% of physical memory]\n"
    "  --report FILE.json     write counts, timings and settings as JSON (- for standard output)\n"
    "  --json                 the same report on standard output (progress stays on stderr)\n"
    "  --quiet, -q            no progress or warnings on stderr\n"
    "batch:\n"
    "  --batch LIST.txt|DIR   bake every file named in LIST.txt (one per line, # comments) or\n"
    "                         every .glb/.gltf in DIR; -o, --stream and --report then name\n"
    "                         folders (OUT/NAME.glb, ...). Goes on past a bad file, prints a\n"
    "                         summary with every failure; exit code 1 if any file failed\n";

int usage_error(const std::string& message) { return poselod::usage_error("bake", message); }

int parse_bake(ArgReader& args, BakeOptions* o) {
  std::vector<std::string> positional;
  std::string arg;
  while (args.next(&arg)) {
    auto need = [&](std::string* v) { return args.value(v); };
    std::string v;
    if (arg == "--help" || arg == "-h") {
      std::fputs(kBakeHelp, stdout);
      return -1;
    } else if (arg == "-o" || arg == "--output") {
      if (!need(&o->output)) return usage_error(arg + " needs a file name");
    } else if (arg == "-i" || arg == "--input") {  // gltfpack's -i
      std::string in;
      if (!need(&in)) return usage_error(arg + " needs a file name");
      positional.push_back(in);
    } else if (arg == "--ratio" || arg == "-si") {  // gltf-transform simplify --ratio, gltfpack -si
      if (!need(&v) || !parse_double(v, &o->ratio) || !(o->ratio > 0 && o->ratio <= 1))
        return usage_error(arg + " needs a number in (0, 1]");
    } else if (arg == "--triangles") {
      if (!need(&v) || !parse_size(v, &o->triangles) || o->triangles == 0)
        return usage_error("--triangles needs a positive integer");
    } else if (arg == "--max-error") {
      if (!need(&v) || !parse_double(v, &o->max_error) || !(o->max_error >= 0))
        return usage_error(arg + " needs a non-negative number");
    } else if (arg == "--method") {
      if (!need(&v)) return usage_error("--method needs pose, static or dsd");
      if (v == "pose")
        o->method = Method::kPose;
      else if (v == "static")
        o->method = Method::kStatic;
      else if (v == "dsd")
        o->method = Method::kDsd;
      else
        return usage_error("--method must be pose, static or dsd, not '" + v + "'");
    } else if (arg == "--placement") {
      if (!need(&v)) return usage_error("--placement needs optimal or subset");
      if (v == "optimal")
        o->placement = Placement::kOptimal;
      else if (v == "subset")
        o->placement = Placement::kSubset;
      else
        return usage_error("--placement must be optimal or subset, not '" + v + "'");
    } else if (arg == "--poses") {
      if (!need(&v) || !parse_size(v, &o->poses.pose_count) || o->poses.pose_count == 0 || o->poses.pose_count > 4096)
        return usage_error("--poses needs an integer in [1, 4096]");
    } else if (arg == "--seed") {
      size_t seed = 0;
      if (!need(&v) || !parse_size(v, &seed)) return usage_error("--seed needs a non-negative integer");
      o->poses.seed = uint64_t(seed);
    } else if (arg == "--sampler") {
      if (!need(&v)) return usage_error("--sampler needs lhs, stratified or random");
      if (v == "lhs")
        o->poses.sampler = SamplerKind::kLatinHypercube;
      else if (v == "stratified")
        o->poses.sampler = SamplerKind::kStratified;
      else if (v == "random")
        o->poses.sampler = SamplerKind::kRandom;
      else
        return usage_error("--sampler must be lhs, stratified or random, not '" + v + "'");
    } else if (arg == "--pose-source") {
      if (!need(&v) || (v != "auto" && v != "clips" && v != "fitted" && v != "table" && v != "mixed"))
        return usage_error("--pose-source must be auto, clips, fitted, table or mixed");
      o->poses.source = v;
    } else if (arg == "--clips") {
      if (!need(&o->poses.clips) || o->poses.clips.empty()) return usage_error("--clips needs all, none or NAME,NAME");
    } else if (arg == "--clip-fraction") {
      if (!need(&v) || !parse_double(v, &o->poses.clip_fraction) || o->poses.clip_fraction < 0 || o->poses.clip_fraction > 1)
        return usage_error("--clip-fraction needs a number in [0, 1]");
    } else if (arg == "--pose-config") {
      if (!need(&o->pose_config)) return usage_error("--pose-config needs a file name");
    } else if (arg == "--bind-weight") {
      if (!need(&v) || !parse_double(v, &o->poses.bind_weight) || o->poses.bind_weight < 0 || o->poses.bind_weight >= 1)
        return usage_error("--bind-weight needs a number in [0, 1)");
    } else if (arg == "--influences") {
      size_t n = 0;
      if (!need(&v) || !parse_size(v, &n) || n < 1 || n > 8) return usage_error("--influences needs an integer in [1, 8]");
      o->influence_cap = uint32_t(n);
    } else if (arg == "--pose-flip-check") {
      if (!need(&v) || (v != "on" && v != "off")) return usage_error("--pose-flip-check must be on or off");
      o->pose_flip_check = v == "on";
    } else if (arg == "--flip-check-poses") {
      size_t n = 0;
      if (!need(&v) || !parse_size(v, &n) || n > 64) return usage_error("--flip-check-poses needs an integer in [0, 64]");
      o->flip_check_poses = uint32_t(n);
    } else if (arg == "--fold-weight") {
      double w = 0;
      if (!need(&v) || !parse_double(v, &w) || w < 0) return usage_error("--fold-weight needs a non-negative weight");
      o->fold_weight = float(w);
    } else if (arg == "--regularize") {
      double w = 0;
      if (!need(&v) || !parse_double(v, &w) || w < 0) return usage_error("--regularize needs a non-negative weight");
      o->regularize = float(w);
    } else if (arg == "--border-weight") {
      double w = 0;
      if (!need(&v) || !parse_double(v, &w) || w < 0) return usage_error("--border-weight needs a non-negative number");
      o->border_weight = float(w);
    } else if (arg == "--stream") {
      if (!need(&o->stream) || o->stream.empty()) return usage_error("--stream needs a file name");
    } else if (arg == "--lods") {
      if (!need(&v)) return usage_error("--lods needs ratios, e.g. 0.5,0.25,0.1");
      o->lods.clear();
      size_t at = 0;
      while (at <= v.size()) {
        const size_t comma = std::min(v.find(',', at), v.size());
        double r = 0;
        if (!parse_double(v.substr(at, comma - at), &r) || !(r > 0 && r < 1) || (!o->lods.empty() && !(r < o->lods.back())))
          return usage_error("--lods needs decreasing ratios in (0, 1), e.g. 0.5,0.25,0.1, not '" + v + "'");
        o->lods.push_back(r);
        at = comma + 1;
      }
      if (o->lods.size() > 16) return usage_error("--lods takes at most 16 levels");
    } else if (arg == "--lod-pixels") {
      double p = 0;
      if (!need(&v) || !parse_double(v, &p) || !(p > 0)) return usage_error("--lod-pixels needs a positive number");
      o->lod_pixels = float(p);
    } else if (arg == "--lod-viewport") {
      double h = 0;
      if (!need(&v) || !parse_double(v, &h) || !(h >= 1)) return usage_error("--lod-viewport needs a height in pixels");
      o->lod_viewport = float(h);
    } else if (arg == "--level-errors") {
      size_t n = 0;
      if (!need(&v) || !parse_size(v, &n) || n < 2 || n > 256) return usage_error("--level-errors needs an integer in [2, 256]");
      o->level_error_levels = uint32_t(n);
    } else if (arg == "--level-error-poses") {
      size_t n = 0;
      if (!need(&v) || !parse_size(v, &n) || n < 1 || n > 256)
        return usage_error("--level-error-poses needs an integer in [1, 256]");
      o->level_error_poses = uint32_t(n);
    } else if (arg == "--stream-chunk") {
      size_t n = 0;
      if (!need(&v) || !parse_size(v, &n) || n < 256 || n > (size_t(1) << 28))
        return usage_error("--stream-chunk needs a size in bytes in [256, 2^28]");
      o->stream_chunk_bytes = uint32_t(n);
    } else if (arg == "--threads") {
      size_t n = 0;
      if (!need(&v) || !parse_size(v, &n) || n > 1024) return usage_error("--threads needs an integer in [0, 1024]");
      o->threads = int(n);
    } else if (arg == "--max-memory") {
      if (!need(&v) || !parse_memory_size(v, &o->max_memory) || o->max_memory == 0)
        return usage_error("--max-memory needs a size in bytes, or with K, M or G (e.g. 4G)");
    } else if (arg == "--batch") {
      if (!need(&o->batch) || o->batch.empty()) return usage_error("--batch needs a list file or a folder");
    } else if (arg == "--report") {
      if (!need(&o->report) || o->report.empty()) return usage_error("--report needs a file name (- for standard output)");
    } else if (arg == "--json") {
      o->report = "-";
    } else if (arg == "--quiet" || arg == "-q") {
      o->quiet = true;
    } else if (arg.rfind("-", 0) == 0 && arg.size() > 1) {
      return usage_error("unknown option '" + arg + "' for bake");
    } else {
      positional.push_back(arg);
    }
  }
  if (!o->batch.empty()) {
    if (o->report == "-") return usage_error("--json and --report - are for one file; in batch mode --report names a folder");
    if (!positional.empty()) return usage_error("--batch takes its inputs from the list or folder, not from the command line");
    if (o->output.empty()) return usage_error("--batch needs an output folder (-o OUTDIR)");
    return 0;
  }
  if (positional.size() != 1) return usage_error("bake needs exactly one input file");
  o->input = positional[0];
  if (o->output.empty()) return usage_error("bake needs an output file (-o OUT.glb)");
  if (!o->stream.empty() && (o->stream == o->output || o->stream == o->report))
    return usage_error("--stream must name a file other than the other outputs");
  return 0;  // the rest of the outputs' checks are run_bake's, before it loads anything
}

}  // namespace

int bake_main(ArgReader& args) {
  BakeOptions options;
  const int r = parse_bake(args, &options);
  if (r < 0) return 0;  // --help
  if (r != 0) return r;
  if (!options.batch.empty()) {
    std::vector<BatchResult> results;
    return run_batch(options, options.batch, &results);
  }
  return run_bake(options);
}

}  // namespace poselod

// SPDX-License-Identifier: MIT
// `poselod bake` options: one declaration each (cli/command_line.h) gives the parser, the --help
// text and the usage error; then the checks that involve several options.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "bake_command.h"
#include "batch_command.h"
#include "cli/cli_args.h"
#include "cli/command_line.h"
#include "memory_budget.h"

namespace poselod {
namespace {

const char* kUsage =
    "usage: poselod bake IN.glb -o OUT.glb [options]      (or -i IN.glb, as gltfpack)\n"
    "       poselod bake --batch LIST.txt|DIR -o OUTDIR [options]\n";

// "0.5,0.25,0.1": decreasing ratios in (0, 1), at most `max` of them (more: `*too_many`).
bool parse_ratios(const std::string& text, std::vector<double>* ratios, bool* too_many) {
  ratios->clear();
  *too_many = false;
  size_t at = 0;
  while (at <= text.size()) {
    const size_t comma = std::min(text.find(',', at), text.size());
    double r = 0;
    if (!parse_double(text.substr(at, comma - at), &r) || !(r > 0 && r < 1) || (!ratios->empty() && !(r < ratios->back())))
      return false;
    ratios->push_back(r);
    at = comma + 1;
  }
  *too_many = ratios->size() > 16;
  return true;
}

// The --lods rule: its message names the list that breaks it.
Rule lod_ratios() {
  Rule rule;
  rule.missing = "needs ratios, e.g. 0.5,0.25,0.1";
  rule.check = CLI::Validator(
      [](std::string& text) {
        std::vector<double> ratios;
        bool too_many = false;
        if (!parse_ratios(text, &ratios, &too_many))
          return "needs decreasing ratios in (0, 1), e.g. 0.5,0.25,0.1, not '" + text + "'";
        return too_many ? std::string("takes at most 16 levels") : std::string();
      },
      "");
  return rule;
}

// An error limit: a non-negative number, or inf (no limit).
bool is_error_limit(std::string& v) {
  double e = 0;
  return v == "inf" || (parse_double(v, &e) && e >= 0);
}

double error_limit(const std::string& v) {
  double e = 0;
  return v == "inf" || !parse_double(v, &e) ? HUGE_VAL : e;
}

std::string format_fraction(double f) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", f);
  return text;
}

void declare(CommandLine& cli, BakeOptions* o, std::vector<std::string>* positional) {
  cli.positionals(positional);
  cli.group("files (checked before the input is loaded; none may be the input):");
  cli.value("-o,--output", &o->output, "OUT.glb", "the simplified glTF: .glb (binary) or .gltf (JSON, buffer embedded)",
            text("needs a file name"));
  cli.value("-i,--input", [positional](const std::string& in) { positional->push_back(in); }, "IN.glb",
            "the input, as gltfpack's -i (or give it as the first argument)", text("needs a file name"));

  cli.group("target (the whole file's; the first limit reached stops):");
  cli.alias("-si", "--si");  // gltfpack's -si; gltf-transform simplify's --ratio
  cli.value("--ratio,--si", &o->ratio, "R", "keep R of the triangles, 0 < R <= 1",
            number([](double r) { return r > 0 && r <= 1; }, "needs a number in (0, 1]"));
  cli.value("--triangles", &o->triangles, "N", "keep about N triangles in the whole file (overrides --ratio)",
            integer(1, SIZE_MAX, "needs a positive integer"))
      ->default_str("");
  cli.value("--max-error", [o](const std::string& v) { o->max_error = error_limit(v); }, "E|inf",
            "no mesh's error above E (world units; model units with --per-mesh); inf lifts every ceiling",
            custom(is_error_limit, "needs a non-negative number or inf"))
      ->default_str("");
  cli.value("--max-error-relative", [o](const std::string& v) { o->max_error_relative = error_limit(v); }, "F|inf",
            "no mesh's error above F times the character's bind-pose diagonal (the default ceiling without "
            "--per-mesh)",
            custom([](std::string& v) { return is_error_limit(v) && error_limit(v) > 0; }, "needs a positive number or inf"))
      ->default_str(format_fraction(kDefaultMaxErrorRelative));

  cli.flag("--per-mesh", &o->per_mesh,
           "simplify each mesh on its own to R of its triangles (by default the triangles go where the error over "
           "the whole character is lowest)");

  cli.flag("--keep-pieces", &o->keep_pieces,
           "never leave out a small closed piece (an eye, a tooth) whose removal costs less than the error the "
           "character's budget ends at (by default such pieces are dropped from the simplified glTF, or from the LOD "
           "levels whose error passes their size, and reported)");

  cli.group("method:");
  cli.value("--method", &o->method, "dsd|pose|static",
            "dsd: per-pose quadrics, each collapse costed at the new vertex skinned into every pose (Mohr & Gleicher "
            "2003; measured best, see bench/RESULTS.md); pose: one pose-independent quadric per vertex (DeCoro & "
            "Rusinkiewicz 2005), 3-5x faster; static: bind pose only",
            choice<Method>({{"pose", Method::kPose}, {"static", Method::kStatic}, {"dsd", Method::kDsd}},
                           "needs pose, static or dsd", "must be pose, static or dsd", true))
      ->default_str(to_string(o->method));
  cli.value("--placement", &o->placement, "optimal|subset",
            "optimal: solve for the new vertex; subset: keep an endpoint untouched (half-edge collapse)",
            choice<Placement>({{"optimal", Placement::kOptimal}, {"subset", Placement::kSubset}},
                              "needs optimal or subset", "must be optimal or subset", true))
      ->default_str(to_string(o->placement));

  cli.group("poses:");
  cli.value("--poses", &o->poses.pose_count, "N", "poses to integrate over", integer(1, 4096, "needs an integer in [1, 4096]"));
  cli.value("--seed", &o->poses.seed, "S", "random seed", integer(0, SIZE_MAX, "needs a non-negative integer"));
  cli.value("--sampler", &o->poses.sampler, "lhs|stratified|random",
            "lhs: Latin hypercube; stratified: the paper's recursive stratified sampling",
            choice<SamplerKind>({{"lhs", SamplerKind::kLatinHypercube},
                                 {"stratified", SamplerKind::kStratified},
                                 {"random", SamplerKind::kRandom}},
                                "needs lhs, stratified or random", "must be lhs, stratified or random", true))
      ->default_str("lhs");
  const char* sources = "must be auto, clips, fitted, table or mixed";
  cli.value("--pose-source", &o->poses.source, "auto|clips|fitted|table|mixed", "where poses come from (see README)",
            choice({{"auto", "auto"}, {"clips", "clips"}, {"fitted", "fitted"}, {"table", "table"}, {"mixed", "mixed"}},
                   sources, sources, false));
  cli.value("--clips", &o->poses.clips, "all|none|NAME,NAME", "clips that feed the distribution",
            text("needs all, none or NAME,NAME", false));
  cli.value("--clip-fraction", &o->poses.clip_fraction, "F", "share of clip frames in a mixed pose set",
            number([](double f) { return f >= 0 && f <= 1; }, "needs a number in [0, 1]"));
  cli.value("--pose-config", &o->pose_config, "FILE", "JSON joint patterns -> distributions (format in README)",
            text("needs a file name"));
  cli.value("--bind-weight", &o->poses.bind_weight, "W", "weight of the bind pose in the integral, 0 <= W < 1",
            number([](double w) { return w >= 0 && w < 1; }, "needs a number in [0, 1)"));

  cli.group("validity:");
  cli.value("--influences", &o->influence_cap, "N", "influence cap per vertex", integer(1, 8, "needs an integer in [1, 8]"))
      ->default_str("4, or 8 with JOINTS_1");
  const char* on_off = "must be on or off";
  cli.value("--pose-flip-check", &o->pose_flip_check, "on|off", "reject collapses that flip a face in sampled poses",
            choice({{"on", "1"}, {"off", "0"}}, on_off, on_off, false))
      ->default_str(o->pose_flip_check ? "on" : "off");
  cli.value("--flip-check-poses", &o->flip_check_poses, "N", "sampled poses used by the flip check",
            integer(0, 64, "needs an integer in [0, 64]"));
  auto weight = [](const std::string& message) { return number([](double w) { return w >= 0; }, message); };
  cli.value("--border-weight", &o->border_weight, "W", "weight of open-border constraint planes",
            weight("needs a non-negative number"));
  cli.value("--fold-weight", &o->fold_weight, "W",
            "constraint planes along folded edges, so thin sheets and shells keep their rims; 0 = plain QSlim",
            weight("needs a non-negative weight"));
  cli.value("--regularize", &o->regularize, "W",
            "point quadric at each vertex, W x its area weight (meshoptimizer 1.x uses 0.1); keeps thin parts, evens "
            "out triangles",
            weight("needs a non-negative weight"));
  cli.value("--pose-norm", &o->pose_norm, "P",
            "dsd: combine each collapse's per-pose errors as their power mean with exponent P; 1 = mean, 2 = root mean "
            "square, larger = nearer the worst pose",
            number([](double p) { return p >= 1 && p <= 16; }, "needs a number in [1, 16]"));

  cli.group("levels (progressive mesh):");
  cli.value("--stream", &o->stream, "OUT.plod",
            "also write the progressive stream: base mesh, vertex splits in checksummed chunks and the measured level "
            "errors (runtime/docs/plod_format.md)",
            text("needs a file name", false));
  cli.value("--lods", [o](const std::string& text) { bool too_many = false; parse_ratios(text, &o->lods, &too_many); },
            "R,R,...",
            "write OUT.glb as a glTF LOD chain: the original meshes plus one level per ratio (decreasing, each in "
            "(0, 1)), linked by MSFT_lod with MSFT_screencoverage from the measured errors; --ratio is unused",
            lod_ratios());
  cli.value("--lod-pixels", &o->lod_pixels, "P", "screen error (pixels) the coverage values allow",
            number([](double p) { return p > 0; }, "needs a positive number"));
  cli.value("--lod-viewport", &o->lod_viewport, "H", "viewport height (pixels) they assume",
            number([](double h) { return h >= 1; }, "needs a height in pixels"));
  cli.value("--level-errors", &o->level_error_levels, "N", "levels measured for the error table (log-uniform)",
            integer(2, 256, "needs an integer in [2, 256]"));
  cli.value("--level-error-poses", &o->level_error_poses, "N", "sampled poses the error table is measured in",
            integer(1, 256, "needs an integer in [1, 256]"));
  cli.value("--stream-chunk", &o->stream_chunk_bytes, "BYTES", "target size of a refinement chunk, before compression",
            integer(256, size_t(1) << 28, "needs a size in bytes in [256, 2^28]"));
  cli.value("--stream-position-bits", &o->stream_quantization.position_bits, "N",
            "bits of the stream's position grid (one grid over every mesh's box)", integer(1, 16, "needs an integer in [1, 16]"));
  cli.value("--stream-normal-bits", &o->stream_quantization.normal_bits, "N",
            "bits per octahedral lane of the stream's normals and tangents", integer(2, 16, "needs an integer in [2, 16]"));
  cli.value("--stream-attribute-bits", &o->stream_quantization.generic_bits, "N",
            "bits of the stream's UVs, colours and other attributes, over each component's range",
            integer(1, 16, "needs an integer in [1, 16]"));
  cli.value("--stream-weight-bits", &o->stream_quantization.weight_bits, "N",
            "bits of the stream's influence weights (integers summing to 2^N - 1)", integer(8, 16, "needs an integer in [8, 16]"));

  cli.group("glTF output:");
  cli.flag("--quantize", &o->quantize,
           "write OUT.glb with quantized vertex data (KHR_mesh_quantization: 14-bit positions, 8-bit normals, 12-bit "
           "UVs, 16-bit weights), for the simplified meshes or the LOD chain");
  cli.flag("--compress", &o->compress,
           "also code its buffers with meshoptimizer (EXT_meshopt_compression, as gltfpack's compression writes; "
           "three.js needs MeshoptDecoder)");

  cli.group("run:");
  cli.value("--threads", &o->threads, "N", "worker threads, 0 = all", integer(0, 1024, "needs an integer in [0, 1024]"));
  cli.value("--max-memory", &o->max_memory, "SIZE",
            "refuse, before allocating, a bake estimated to need more memory (bytes, or with K, M, G: 512M, 4G)",
            custom(
                [](std::string& text) {
                  uint64_t bytes = 0;
                  if (!parse_memory_size(text, &bytes) || bytes == 0) return false;
                  text = std::to_string(bytes);
                  return true;
                },
                "needs a size in bytes, or with K, M or G (e.g. 4G)"))
      ->default_str("90% of physical memory");
  // --report and --json set the same thing: the last one given wins.
  cli.value("--report", &o->report, "FILE.json", "write counts, timings and settings as JSON (- for standard output)",
            text("needs a file name (- for standard output)", false))
      ->trigger_on_parse();
  cli.flag("--json", [o] { o->report = "-"; }, "the same report on standard output (progress stays on stderr)")
      ->trigger_on_parse();
  cli.flag("-q,--quiet", &o->quiet, "no progress or warnings on stderr");

  cli.group("batch:");
  cli.value("--batch", &o->batch, "LIST.txt|DIR",
            "bake every file named in LIST.txt (one per line, # comments) or every .glb/.gltf in DIR; -o, --stream "
            "and --report then name folders (OUT/NAME.glb, ...). Goes on past a bad file, prints a summary with "
            "every failure; exit code 1 if any file failed",
            text("needs a list file or a folder", false));
}

// 0, or the usage error of options that do not go together.
int check_bake(const CommandLine& cli, const std::vector<std::string>& positional, BakeOptions* o) {
  if (!o->batch.empty()) {
    if (o->report == "-")
      return cli.usage_error("--json and --report - are for one file; in batch mode --report names a folder");
    if (!positional.empty())
      return cli.usage_error("--batch takes its inputs from the list or folder, not from the command line");
    if (o->output.empty()) return cli.usage_error("--batch needs an output folder (-o OUTDIR)");
    return 0;
  }
  if (!std::isnan(o->max_error) && !std::isnan(o->max_error_relative))
    return cli.usage_error("--max-error and --max-error-relative set the same ceiling: give one of them");
  if (positional.size() != 1) return cli.usage_error("bake needs exactly one input file");
  o->input = positional[0];
  if (o->output.empty()) return cli.usage_error("bake needs an output file (-o OUT.glb)");
  if (!o->stream.empty() && (o->stream == o->output || o->stream == o->report))
    return cli.usage_error("--stream must name a file other than the other outputs");
  return 0;  // the rest of the outputs' checks are run_bake's, before it loads anything
}

}  // namespace

int bake_main(const std::vector<std::string>& args) {
  BakeOptions options;
  std::vector<std::string> positional;
  CommandLine cli("bake", kUsage);
  declare(cli, &options, &positional);
  int r = cli.parse(args);
  if (r == 0) r = check_bake(cli, positional, &options);
  if (r == kHelpShown) return 0;
  if (r != 0) return r;
  if (!options.batch.empty()) {
    std::vector<BatchResult> results;
    return run_batch(options, options.batch, &results);
  }
  return run_bake(options);
}

}  // namespace poselod

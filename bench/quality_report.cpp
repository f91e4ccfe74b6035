// SPDX-License-Identifier: MIT
#include "quality_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <thread>

namespace poselod {
namespace quality {

namespace {

// RESULTS.md from this line on is the performance section, written by hand from bench_scale and
// bench_playback; a new quality run keeps it.
constexpr const char* kPerformanceMarker = "<!-- performance: kept by bench_quality -->";

// The label of the regularized bind-pose baseline, the multi-part tables' second reference.
const std::string kStaticReg = "static+fold0+reg0.1 optimal";

// A column per ratio: " 10% |" ..., then the separator line's cells.
void write_ratio_columns(std::ostream& md, const std::vector<double>& ratios) {
  for (double r : ratios) md << " " << fmt(100 * r, "%.0f") << "% |";
  md << "\n|---|";
  for (size_t i = 0; i < ratios.size(); ++i) md << "---|";
  md << "\n";
}

// Per model: `summarized`'s ratios to meshoptimizer.
void write_model_summary(std::ostream& md, const Results& all, const std::string& summarized,
                         const std::string& mo_label, const std::vector<double>& ratios) {
  md << "## Summary: " << summarized << " vs meshoptimizer (Hausdorff mean / max ratio)\n\n| model |";
  write_ratio_columns(md, ratios);
  for (const auto& model : all) {
    md << "| " << model.first << " |";
    for (double r : ratios) {
      const auto& rows = model.second.at(r);
      const Row& p = rows.at(summarized);
      const Row& m = rows.at(mo_label);
      if (!(m.m.hausdorff_mean > 1e-6 * m.m.diagonal)) {
        md << " meshoptimizer cannot simplify it (" << m.triangles << " triangles) |";
        continue;
      }
      md << " " << fmt(p.m.hausdorff_mean / m.m.hausdorff_mean) << " / " << fmt(p.m.hausdorff_max / m.m.hausdorff_max)
         << (!within_target(m) ? " (meshoptimizer short: " + std::to_string(m.triangles) + ")" : "")
         << " |";
    }
    md << "\n";
  }
  md << "\n";
}

// Every method's geometric-mean ratio to meshoptimizer over the models (where meshoptimizer
// changed the model at all), per target: the basis for the bake's default.
void write_method_summary(std::ostream& md, const Results& all, const std::vector<MethodCase>& methods,
                          const std::vector<double>& ratios) {
  md << "\n## Summary: every method against meshoptimizer (geometric mean over models of the Hausdorff mean "
        "ratio; in brackets the max ratio)\n\n| method |";
  write_ratio_columns(md, ratios);
  for (const MethodCase& method : methods) {
    if (method.meshopt) continue;
    md << "| " << method.label << " |";
    for (double r : ratios) {
      double log_mean = 0, log_max = 0;
      int n = 0;
      for (const auto& model : all) {
        const auto& rows = model.second.at(r);
        const Row& p = rows.at(method.label);
        const Row& m = rows.at(methods.back().label);
        if (!(m.m.hausdorff_mean > 1e-6 * m.m.diagonal) || !(p.m.hausdorff_mean > 0)) continue;
        log_mean += std::log(p.m.hausdorff_mean / m.m.hausdorff_mean);
        log_max += std::log(p.m.hausdorff_max / m.m.hausdorff_max);
        ++n;
      }
      md << " " << (n ? fmt(std::exp(log_mean / n)) + " (" + fmt(std::exp(log_max / n)) + ")" : std::string("-")) << " |";
    }
    md << "\n";
  }
}

// The poselod rows of the multi-part cases against meshoptimizer and static+reg.
void write_multipart_summary(std::ostream& md, const Results& all_multipart, const std::vector<MethodCase>& methods,
                             const std::vector<double>& ratios) {
  const std::string mo_label = methods.back().label;
  md << "#### Summary: poselod against meshoptimizer and static+reg (Hausdorff mean / max ratio)\n\n"
     << "| model | method |";
  for (double r : ratios)
    md << " " << fmt(100 * r, "%.0f") << "% x mo | " << fmt(100 * r, "%.0f") << "% x static+reg |";
  md << "\n|---|---|";
  for (size_t i = 0; i < ratios.size(); ++i) md << "---|---|";
  md << "\n";
  for (const auto& model : all_multipart)
    for (const MethodCase& method : methods) {
      if (method.meshopt || method.uncut || method.label == kStaticReg) continue;
      md << "| " << model.first << " | " << method.label << " |";
      for (double r : ratios) {
        const auto& rows = model.second.at(r);
        const Row& p = rows.at(method.label);
        for (const std::string& base : {mo_label, kStaticReg}) {
          if (!rows.count(base) || !(rows.at(base).m.hausdorff_mean > 1e-6 * p.m.diagonal)) {
            md << " - |";
            continue;
          }
          const Row& b = rows.at(base);
          md << " " << fmt(p.m.hausdorff_mean / b.m.hausdorff_mean) << " / "
             << fmt(p.m.hausdorff_max / b.m.hausdorff_max) << " |";
        }
      }
      md << "\n";
    }
}

}  // namespace

std::string pct(double x) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.3f", 100 * x);
  return b;
}

std::string fmt(double x, const char* f) {
  char b[32];
  std::snprintf(b, sizeof(b), f, x);
  return b;
}

void write_intro(std::ostream& md, const std::string& cpu, size_t samples) {
  md << "# Quality: pose-aware error on held-out motion\n\n"
     << "Machine: " << cpu << ", " << std::thread::hardware_concurrency()
     << " hardware threads, Release build. What these numbers led to is written up in the README's Quality "
        "section.\n\n"
     << "Produced by `build/bin/bench_quality` (see the end of this file for the command). Every bake uses 32 poses "
        "and seed 1 and no error ceiling (`--max-error inf`, so that every method is compared at the same triangle "
        "count); the measure uses other motion (listed per model), seed 7 and "
     << samples
     << " area samples per surface and pose. Distances are the two-sided Hausdorff distance (max over area samples "
        "and vertices, both ways) and the RMS distance, per pose, as a percentage of the reference's bind-pose "
        "bounding-box diagonal; `mean`, `max` and `p95` are over the test poses. `x mo` is the ratio to "
        "meshoptimizer at the same target (below 1: better than meshoptimizer).\n\n"
     << "Methods, all in the same engine unless named otherwise: `pose` = pose-independent quadrics (DeCoro & "
        "Rusinkiewicz 2005); `dsd` = per-pose quadrics, each collapse costed at the new vertex skinned into every pose "
        "(Mohr & Gleicher 2003); `static` = bind-pose quadrics; `optimal` / `subset` placement. By default every "
        "method has fold planes (`--fold-weight 1`: constraint planes along folded edges, so thin sheets keep their "
        "rims); `+fold0` is without them, i.e. plain QSlim planes; `+reg0.1` adds meshoptimizer 1.x-style "
        "regularization (a point quadric at each vertex, weight 0.1), so `static+fold0+reg0.1` is the regularized "
        "bind-pose simplifier that meshoptimizer 1.x ships. `meshoptimizer` = Debian's libmeshoptimizer "
        "`meshopt_simplify` on the bind-pose positions, weights carried by the vertex subset.\n\n";
}

void write_case_heading(std::ostream& sec, const ModelCase& mc, size_t triangles, size_t meshes, size_t poses) {
  sec << (mc.multipart ? "### " : "## ") << mc.name << "\n\n";
  if (mc.multipart) sec << mc.cut << ": ";
  sec << triangles << " triangles, " << meshes << " meshes, " << poses << " test poses: " << mc.held_out << ".\n\n";
}

void write_ratio_heading(std::ostream& sec, bool multipart, double ratio, size_t triangles) {
  sec << "**" << fmt(100 * ratio, "%.0f") << "%** (target " << size_t(std::llround(ratio * double(triangles)))
      << " triangles)\n\n";
  if (multipart)
    sec << "| method | triangles | Hausdorff mean | max | p95 | RMS mean | mean x mo | max x mo | "
           "mean x static+reg | max x static+reg | mesh error max / median (ratio) | bake s |\n"
        << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  else
    sec << "| method | triangles | Hausdorff mean | max | p95 | RMS mean | mean x mo | max x mo | bake s |\n"
        << "|---|---|---|---|---|---|---|---|---|\n";
}

void write_ratio_table(std::ostream& sec, bool multipart, const std::vector<MethodCase>& methods,
                       const RatioRows& rows) {
  const Row& mo_row = rows.at(methods.back().label);
  const bool mo_ok = mo_row.m.hausdorff_mean > 1e-6 * mo_row.m.diagonal;  // meshoptimizer changed the model
  const bool reg_ok = rows.count(kStaticReg) && rows.at(kStaticReg).m.hausdorff_mean > 0;
  for (const MethodCase& method : methods) {
    const Row& r = rows.at(method.label);
    const double d = r.m.diagonal;
    sec << "| " << r.method << " | " << r.triangles << (within_target(r) ? "" : " (short)")
        << " | " << pct(r.m.hausdorff_mean / d) << " | " << pct(r.m.hausdorff_max / d) << " | "
        << pct(r.m.hausdorff_p95 / d) << " | " << pct(r.m.rms_mean / d) << " | "
        << (mo_ok ? fmt(r.m.hausdorff_mean / mo_row.m.hausdorff_mean) : std::string("-")) << " | "
        << (mo_ok ? fmt(r.m.hausdorff_max / mo_row.m.hausdorff_max) : std::string("-")) << " | ";
    if (multipart) {
      const Row* g = reg_ok ? &rows.at(kStaticReg) : nullptr;
      sec << (g ? fmt(r.m.hausdorff_mean / g->m.hausdorff_mean) : std::string("-")) << " | "
          << (g ? fmt(r.m.hausdorff_max / g->m.hausdorff_max) : std::string("-")) << " | ";
      if (r.has_spread)
        sec << pct(r.mesh_error_max / d) << " / " << pct(r.mesh_error_median / d) << " ("
            << (r.mesh_error_median > 0 ? fmt(r.mesh_error_max / r.mesh_error_median, "%.1f") : std::string("-"))
            << ") | ";
      else
        sec << "- | ";
    }
    sec << fmt(r.seconds) << " |\n";
  }
  sec << "\n";
}

void write_border_notes(std::ostream& sec, const CaseRows& rows, const std::vector<double>& ratios) {
  // What the shared borders hold: locked with --per-mesh, joined (and what still stays locked)
  // under the character's budget.
  const auto& first = rows.at(ratios[0]);
  const auto locked = first.find("dsd optimal per-mesh"), joined = first.find("dsd optimal");
  const auto share = [](const Row& r) {
    return std::to_string(r.shared_border_vertices) + " of " + std::to_string(r.vertices) + " vertices (" +
           fmt(100.0 * double(r.shared_border_vertices) / double(std::max<size_t>(r.vertices, 1)), "%.1f") + "%)";
  };
  if (locked != first.end() && locked->second.has_spread)
    sec << "Shared borders: " << share(locked->second)
        << " lie on borders between pieces and are locked with `--per-mesh`";
  if (joined != first.end() && joined->second.has_spread)
    sec << (locked != first.end() ? "; " : "Shared borders: ") << share(joined->second)
        << " stay locked under the character's budget, which joins the pieces that meet (tools/bake/join_pieces.h).";
  std::string missed;
  for (double ratio : ratios)
    for (const auto& [label, r] : rows.at(ratio))
      if (r.has_spread && !within_target(r))
        missed += std::string(missed.empty() ? "" : "; ") + "`" + label + "` at " + fmt(100 * ratio, "%.0f") +
                  "%: " + std::to_string(r.triangles) + " for " + std::to_string(r.target);
  sec << (missed.empty() ? " Every poselod bake reached its target." : " Short of the target: " + missed + ".")
      << "\n\n";
}

bool within_target(const Row& r) { return r.triangles <= r.target * 102 / 100 + 1; }

void write_target_check(std::ostream& md, const Results& all, const Results& all_multipart, const std::string& label,
                        const std::vector<double>& ratios) {
  md << "\n## Targets reached\n\n"
     << "Every case at every ratio, baked with `" << label << "` (the bake's default): the triangles against the "
        "target, whether they are within 2% of it, and where they are not, what the bake said (its warnings, "
        "naming the meshes that kept the triangles and why).\n\n"
     << "| model | ratio | triangles / target | within 2% | the bake's reason |\n|---|---|---|---|---|\n";
  size_t cases = 0, reached = 0;
  for (const Results* results : {&all, &all_multipart})
    for (const auto& [name, case_rows] : *results)
      for (double ratio : ratios) {
        const auto at = case_rows.find(ratio);
        if (at == case_rows.end() || !at->second.count(label)) continue;
        const Row& r = at->second.at(label);
        const bool ok = within_target(r);
        ++cases;
        reached += ok;
        std::string reason = ok ? "" : r.short_reason.empty() ? "(none given)" : r.short_reason;
        std::replace(reason.begin(), reason.end(), '|', '/');
        md << "| " << name << " | " << fmt(100 * ratio, "%.0f") << "% | " << r.triangles << " / " << r.target
           << " | " << (ok ? "yes" : "**no**") << " | " << reason << " |\n";
      }
  md << "\n" << reached << " of " << cases << " within 2% of the target.\n";
}

void write_picture(std::ostream& sec, const std::string& name, const std::string& label, double ratio,
                   const std::string& worst) {
  sec << "Worst test pose of `" << label << "` at " << fmt(100 * ratio, "%.0f") << "%: `" << worst << "`.\n\n"
      << "![" << name << " error](results/" << name << "_error.png)\n\n";
}

void write_summaries(std::ostream& md, const Results& all, const std::vector<MethodCase>& methods,
                     const std::vector<double>& ratios) {
  // Per model: the pose method's and the bake default's ratios to meshoptimizer.
  for (const char* summarized : {"pose optimal", "dsd optimal"}) {
    if (all.empty()) break;
    bool present = false;
    for (const MethodCase& m : methods) present |= m.label == summarized;
    if (!present) continue;
    write_model_summary(md, all, summarized, methods.back().label, ratios);
  }
  if (!all.empty()) write_method_summary(md, all, methods, ratios);
}

void write_multipart_section(std::ostream& md, const Results& all_multipart, const std::string& notes,
                             const std::string& tables, const std::vector<MethodCase>& methods,
                             const std::vector<double>& ratios, double seconds) {
  md << "\n## Multi-part characters\n\n"
     << "Characters made of many meshes, as bodies exported in parts are: the figure and Xbot's body cut into one "
        "mesh per dominant joint (`split_mesh_by_joint`, tools/procedural/piece_split.h), neighbouring pieces "
        "meeting along open borders whose vertices coincide. Each is measured on the same held-out motion and test "
        "poses as its uncut version above, against the cut character. Under the character's budget (the default) the bake joins pieces that meet into one mesh "
        "(tools/bake/join_pieces.h), so both sides of a border collapse together and the pieces stay joined at every "
        "level; with `--per-mesh` it locks the borders in both pieces (tools/bake/shared_borders.h): those vertices "
        "never collapse, so the pieces' simplest levels hold more triangles than a whole mesh's would and a low target "
        "may not be reached. meshoptimizer simplifies each piece on its own and does not keep their borders joined.\n\n"
     << "Methods: `dsd optimal` is the bake's default, one error budget for the whole file (the triangles go where "
        "the pose-aware error is lowest over all meshes); `dsd optimal per-mesh` is `--per-mesh` (each mesh to the "
        "ratio on its own); `static+fold0+reg0.1 optimal` (`static+reg`) is the regularized bind-pose baseline, "
        "also under the character's budget; `dsd optimal uncut` is the bake's default on the character before the "
        "cut (no borders to lock), measured against the same pieces: what the cut costs; `meshoptimizer` as above. "
        "`x static+reg` is the ratio to `static+reg` at "
        "the same target. `mesh error max / median` is, over the meshes, the largest and the median of each mesh's "
        "own error at its level as the bake reports it (`error` under the character's budget, `max_error` times the "
        "mesh's error scale with `--per-mesh`; the bake's estimate, not the measured distance), as a percentage of "
        "the diagonal, and in brackets their ratio: near 1 when the meshes share one error, large when some meshes "
        "were simplified much further than others.\n\n"
     << notes << tables;
  write_multipart_summary(md, all_multipart, methods, ratios);
  md << "\nThe multi-part cases took " << fmt(seconds / 60.0, "%.1f") << " minutes of this run.\n";
}

void write_run_line(std::ostream& md, int argc, char** argv, double minutes) {
  md << "\nRun: `" << argv[0];
  for (int i = 1; i < argc; ++i) md << " " << argv[i];
  md << "` from the repository root (Release build), " << fmt(minutes, "%.1f") << " minutes on this machine.\n";
}

std::string cpu_name() {
  std::string cpu = "unknown CPU";
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  return cpu;
}

void write_report_file(const std::string& path, const std::string& report) {
  // The performance section (bench_scale, bench_playback) follows a marker line; keep it.
  std::string kept;
  {
    std::ifstream old(path);
    const std::string text((std::istreambuf_iterator<char>(old)), std::istreambuf_iterator<char>());
    const size_t at = text.find(kPerformanceMarker);
    if (at != std::string::npos) kept = "\n" + text.substr(at);
  }
  std::ofstream(path) << report << kept;
}

}  // namespace quality
}  // namespace poselod

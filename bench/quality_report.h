// SPDX-License-Identifier: MIT
#pragma once

// bench_quality's Markdown report: the introduction, each case's tables (every method at every
// ratio, against meshoptimizer and, for the characters in pieces, against static+reg), the
// summaries over the models, the multi-part section, and the file itself, which keeps the
// hand-written performance section at its end.

#include <cstddef>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "measure/pose_aware_metro.h"
#include "quality_cases.h"

namespace poselod {
namespace quality {

struct Row {
  std::string method;
  double ratio = 0;
  size_t triangles = 0, target = 0;
  Measurement m;
  std::string file;
  double seconds = 0;
  // poselod rows (from the bake report), in world units: each mesh's error ("error" under the
  // character's budget, "max_error" times the mesh's error scale with --per-mesh), its max and
  // median over the meshes; the vertices on borders shared with other meshes (locked).
  bool has_spread = false;
  double mesh_error_max = 0, mesh_error_median = 0;
  size_t shared_border_vertices = 0, vertices = 0;
  // poselod rows: the bake's warnings that say why a target was not reached (its report's
  // "warnings" naming the meshes that stopped and why), joined by "; ".
  std::string short_reason;
};

// Whether a row reached its target within 2% (one triangle of slack for small targets).
bool within_target(const Row& r);

// One case's rows: by ratio, then by method label.
using RatioRows = std::map<std::string, Row>;
using CaseRows = std::map<double, RatioRows>;
// Every case's rows, by case name.
using Results = std::map<std::string, CaseRows>;

// 100 * x with three decimals; x with the printf format `f`.
std::string pct(double x);
std::string fmt(double x, const char* f = "%.2f");

// The title, the machine (`cpu`) and what the columns and methods mean.
void write_intro(std::ostream& md, const std::string& cpu, size_t samples);

// A case's heading: what it is and what it is measured on.
void write_case_heading(std::ostream& sec, const ModelCase& mc, size_t triangles, size_t meshes, size_t poses);

// One ratio's heading and its table's header, then its rows (in the order of `methods`, whose last
// is meshoptimizer).
void write_ratio_heading(std::ostream& sec, bool multipart, double ratio, size_t triangles);
void write_ratio_table(std::ostream& sec, bool multipart, const std::vector<MethodCase>& methods,
                       const RatioRows& rows);

// A multi-part case: how many vertices the shared borders lock, and the targets missed.
void write_border_notes(std::ostream& sec, const CaseRows& rows, const std::vector<double>& ratios);

// The picture of a case and the worst test pose of `label` it shows.
void write_picture(std::ostream& sec, const std::string& name, const std::string& label, double ratio,
                   const std::string& worst);

// The summaries over the single-part models: `pose optimal` and `dsd optimal` per model, then
// every method's geometric mean (`methods`' last is meshoptimizer).
void write_summaries(std::ostream& md, const Results& all, const std::vector<MethodCase>& methods,
                     const std::vector<double>& ratios);

// The multi-part section: what the cases are, `notes` on the cases skipped, their tables
// (`tables`), and the poselod rows' ratios to meshoptimizer and static+reg.
void write_multipart_section(std::ostream& md, const Results& all_multipart, const std::string& notes,
                             const std::string& tables, const std::vector<MethodCase>& methods,
                             const std::vector<double>& ratios, double seconds);

// Every case (single- and multi-part) at every ratio baked with `label`: triangles against the
// target, within 2% or not, and the bake's reason when not.
void write_target_check(std::ostream& md, const Results& all, const Results& all_multipart, const std::string& label,
                        const std::vector<double>& ratios);

// The command line and how long the run took.
void write_run_line(std::ostream& md, int argc, char** argv, double minutes);

// The CPU's model name from /proc/cpuinfo, or "unknown CPU".
std::string cpu_name();

// Writes `report` to `path`, keeping the performance section of the file already there.
void write_report_file(const std::string& path, const std::string& report);

}  // namespace quality
}  // namespace poselod

// SPDX-License-Identifier: MIT
#include "quality_cases.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

#include "gltf/gltf_io.h"
#include "meshopt_baseline.h"
#include "procedural/character_parts.h"
#include "procedural/piece_split.h"
#include "procedural/procedural_gltf.h"

namespace poselod {
namespace quality {

namespace {

bool file_exists(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0;
}

// The procedural inputs, written into the work folder.
struct ProceduralInputs {
  std::string leg_path, figure_path, leg_config;
};

bool write_procedural_inputs(const std::string& work, ProceduralInputs* out, std::string* error) {
  out->leg_path = work + "/leg.glb";
  out->figure_path = work + "/figure.glb";
  out->leg_config = work + "/leg_knee.json";
  LegOptions lo;
  lo.rings = 60;
  lo.segments = 32;
  FigureOptions fo;
  fo.resolution = 96;
  if (!write_rig_gltf(make_leg(lo), out->leg_path, error) || !write_rig_gltf(make_figure(fo), out->figure_path, error))
    return false;
  std::ofstream(out->leg_config) << R"({"joints": [{"match": "Shin", "flex": [0, 90], "toward": "back"}]})";
  return true;
}

void add_procedural_cases(const ProceduralInputs& in, std::vector<ModelCase>* cases) {
  ModelCase leg;
  leg.name = "leg";
  leg.path = in.leg_path;
  leg.pose_source = "table";
  leg.pose_config = in.leg_config;
  leg.test.clips = "all";
  leg.test.sampled = 16;
  leg.held_out = "the Bend clip (knee 0..90..0, 8 frames) and 16 poses sampled with another seed from the same "
                 "0..90 degree knee range; the bake saw its own 32 samples of that range";
  cases->push_back(leg);
  ModelCase fig;
  fig.name = "figure";
  fig.path = in.figure_path;
  fig.clips = "Walk";
  fig.test.clips = "Crouch";
  fig.test.sampled = 16;
  fig.held_out = "the Crouch clip (not given to the bake, which saw Walk), 16 table poses with another seed";
  cases->push_back(fig);
}

// The models of ../shared/models that are there, each measured on motion its bake did not see.
void add_shared_model_cases(const std::string& models_dir, const ProceduralInputs& in,
                            std::vector<ModelCase>* cases) {
  const std::string soldier = models_dir + "/Soldier.glb";
  if (file_exists(models_dir + "/Soldier.glb")) {
    ModelCase c;
    c.name = "Soldier";
    c.path = soldier;
    c.clips = "Idle,Walk";
    c.test.clips = "Run";
    c.test.sampled = 16;
    c.test.anim_from = {in.figure_path};
    c.test.anim_clips = "Crouch";
    c.held_out = "its Run clip (the bake saw Idle and Walk), the figure's Crouch retargeted, 16 table poses with "
                 "another seed";
    cases->push_back(c);
  }
  for (const char* name : {"Xbot", "Ely"}) {
    const std::string p = models_dir + "/" + name + ".glb";
    if (!file_exists(p)) continue;
    ModelCase c;
    c.name = name;
    c.path = p;
    c.test.clips = "none";
    c.test.sampled = 16;
    c.test.anim_from = {soldier, in.figure_path};
    c.test.anim_clips = "Run,Walk,Crouch";
    c.held_out = "Soldier's Run and Walk and the figure's Crouch retargeted by joint name (its own clip is a still "
                 "pose), 16 table poses with another seed";
    if (!file_exists(soldier)) c.test.anim_from = {in.figure_path};
    cases->push_back(c);
  }
  if (file_exists(models_dir + "/FoxClassic.glb")) {
    ModelCase c;
    c.name = "FoxClassic";
    c.path = models_dir + "/FoxClassic.glb";
    c.clips = "none";
    c.test.clips = "all";
    c.test.sampled = 16;
    c.held_out = "its walk clip (the bake saw none: generic default), 16 generic poses with another seed";
    cases->push_back(c);
  }
}

// Cuts the mesh named `mesh` (or the first mesh, when empty) of `in` into one mesh per dominant
// joint (split_mesh_by_joint) and writes the result to `out`.
bool write_pieces(const std::string& in, const std::string& mesh, size_t min_triangles, const std::string& out,
                  size_t* pieces, std::string* error) {
  tinygltf::Model m;
  std::vector<std::string> warnings;
  if (!load_gltf(in, &m, error, &warnings)) return false;
  int node = -1;
  for (size_t n = 0; n < m.nodes.size() && node < 0; ++n) {
    const int k = m.nodes[n].mesh;
    if (k >= 0 && (mesh.empty() || m.meshes[size_t(k)].name == mesh)) node = int(n);
  }
  if (node < 0) {
    *error = in + ": no node draws mesh '" + mesh + "'";
    return false;
  }
  return split_mesh_by_joint(&m, node, min_triangles, pieces, error) && save_gltf(m, out, error);
}

// Multi-part characters: the same characters cut into one mesh per dominant joint, measured on
// the motion their uncut versions are measured on. Cut only when asked for (or with no --only).
bool add_multipart_cases(const std::string& work, const std::string& models_dir, const std::string& only,
                         std::vector<ModelCase>* cases, std::string* notes, std::string* error) {
  for (const ModelCase& uncut : std::vector<ModelCase>(*cases)) {
    const bool figure = uncut.name == "figure";
    if (!figure && uncut.name != "Xbot") continue;
    ModelCase c = uncut;
    c.name = uncut.name + "_pieces";
    if (!wanted(only, c.name)) continue;
    c.path = work + "/" + c.name + ".glb";
    c.uncut_path = uncut.path;
    c.multipart = true;
    const size_t min_triangles = figure ? 40 : 200;
    const std::string mesh = figure ? "" : "Beta_Surface";
    if (!write_pieces(uncut.path, mesh, min_triangles, c.path, &c.pieces, error)) {
      *error = c.name + ": " + *error;
      return false;
    }
    const char* what =
        figure ? "the figure above" : "Xbot's larger skinned mesh `Beta_Surface` (`Beta_Joints` kept whole)";
    c.cut = std::string(what) + " cut with `split_mesh_by_joint` (min_triangles " + std::to_string(min_triangles) +
            ") into " + std::to_string(c.pieces) + " pieces";
    cases->push_back(c);
  }
  // The figure as characters are built: its body in pieces plus eyes, teeth, hair cards, a belt,
  // armour plates and static props (make_parts_character); uncut: the same with the body whole.
  for (const ModelCase& figure : std::vector<ModelCase>(*cases)) {
    if (figure.name != "figure" || !wanted(only, "figure_parts")) continue;
    ModelCase c = figure;
    c.name = "figure_parts";
    c.path = work + "/figure_parts.glb";
    c.uncut_path = work + "/figure_parts_uncut.glb";
    c.multipart = true;
    FigureOptions fo;
    fo.resolution = 96;
    tinygltf::Model cut, whole;
    CharacterParts parts, whole_parts;
    if (!make_parts_character(fo, 40, &cut, &parts, error) || !save_gltf(cut, c.path, error) ||
        !make_parts_character(fo, 0, &whole, &whole_parts, error) || !save_gltf(whole, c.uncut_path, error)) {
      *error = c.name + ": " + *error;
      return false;
    }
    c.pieces = cut.meshes.size();
    c.cut = "the figure above as characters are built (`make_parts_character`, tools/procedural/character_parts.h): its "
            "body cut into " + std::to_string(parts.body.size()) + " pieces, two eyes, teeth and eight belt studs (small closed pieces), "
            "16 two-sided hair cards, a belt and two armour plates (thin closed shells) skinned to one joint each, a "
            "helmet and a sword static on nodes under Head and RightHand; `uncut` is the same character with its body "
            "one mesh";
    cases->push_back(c);
  }
  if (!file_exists(models_dir + "/Xbot.glb") && wanted(only, "Xbot_pieces")) {
    *notes += "Xbot_pieces skipped: no " + models_dir + "/Xbot.glb.\n\n";
    std::fprintf(stderr, "Xbot_pieces skipped: no %s/Xbot.glb\n", models_dir.c_str());
  }
  return true;
}

}  // namespace

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string x; std::getline(ss, x, sep);)
    if (!x.empty()) out.push_back(x);
  return out;
}

bool wanted(const std::string& only, const std::string& name) {
  const auto names = split(only, ',');
  return only.empty() || std::find(names.begin(), names.end(), name) != names.end();
}

bool parse_method(const std::string& spec, MethodCase* out) {
  std::stringstream ss(spec);
  std::string name, placement, budget, rest;
  ss >> name >> placement >> budget >> rest;
  if (!rest.empty() || (!budget.empty() && budget != "per-mesh" && budget != "uncut")) return false;
  MethodCase m;
  m.label = spec;
  // Modifiers: +regW (regularization weight, default 0.1), +foldW (fold weight; the bake's
  // default of 1 when not given, +fold0 for plain QSlim planes), +bindW (weight of the bind pose
  // in the pose integral, default 0.25), +posesN (N sampled poses instead of the bake's 32), +normP
  // (dsd: power mean P over poses instead of the bake's default), +seedS (the pose sampler's seed
  // instead of the bake's 1).
  std::vector<std::string> parts = split(name, '+');
  const std::string base = parts.empty() ? name : parts[0];
  for (size_t i = 1; i < parts.size(); ++i) {
    if (parts[i].rfind("reg", 0) == 0) m.regularize = parts[i].size() > 3 ? std::stof(parts[i].substr(3)) : 0.1f;
    else if (parts[i].rfind("fold", 0) == 0) m.fold = parts[i].size() > 4 ? std::stof(parts[i].substr(4)) : 1.0f;
    else if (parts[i].rfind("bind", 0) == 0) m.bind_weight = parts[i].size() > 4 ? std::stod(parts[i].substr(4)) : 0.25;
    else if (parts[i].rfind("poses", 0) == 0 && parts[i].size() > 5) m.poses = size_t(std::stoul(parts[i].substr(5)));
    else if (parts[i].rfind("norm", 0) == 0 && parts[i].size() > 4) m.pose_norm = std::stof(parts[i].substr(4));
    else if (parts[i].rfind("seed", 0) == 0 && parts[i].size() > 4) m.seed = std::stoull(parts[i].substr(4));
    else return false;
  }
  if (base == "pose") m.method = Method::kPose;
  else if (base == "static") m.method = Method::kStatic;
  else if (base == "dsd") m.method = Method::kDsd;
  else return false;
  if (placement == "optimal" || placement.empty()) m.placement = Placement::kOptimal;
  else if (placement == "subset") m.placement = Placement::kSubset;
  else return false;
  m.per_mesh = budget == "per-mesh";
  m.uncut = budget == "uncut";
  *out = m;
  return true;
}

std::vector<MethodCase> parse_methods(const std::string& specs, bool* ok) {
  std::vector<MethodCase> methods;
  *ok = true;
  for (const std::string& spec : split(specs, ',')) {
    MethodCase m;
    if (!parse_method(spec, &m)) {
      std::fprintf(stderr,
                   "bad method '%s' (expected e.g. 'pose optimal', 'static+reg0.1 subset', 'dsd optimal per-mesh')\n",
                   spec.c_str());
      *ok = false;
    }
    methods.push_back(m);
  }
  methods.push_back({"meshoptimizer " + meshopt_version(), true});
  return methods;
}

bool list_cases(const std::string& work, const std::string& models_dir, const std::string& only,
                std::vector<ModelCase>* cases, std::string* notes, std::string* error) {
  ProceduralInputs in;
  if (!write_procedural_inputs(work, &in, error)) return false;
  add_procedural_cases(in, cases);
  add_shared_model_cases(models_dir, in, cases);
  return add_multipart_cases(work, models_dir, only, cases, notes, error);
}

}  // namespace quality
}  // namespace poselod

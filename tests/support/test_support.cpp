// SPDX-License-Identifier: MIT
#include "test_support.h"

#include <dirent.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

namespace poselod {
namespace test {

SkinningPoses pose_from_locals(const Skeleton& skeleton, const std::vector<NodeTrs>& locals) {
  std::vector<Affine3> l(locals.size()), g;
  for (size_t i = 0; i < locals.size(); ++i)
    l[i] = skeleton.nodes[i].has_matrix ? skeleton.nodes[i].rest_matrix : locals[i].matrix();
  skeleton.globals_from_locals(l, &g);
  const Skin& s = skeleton.skins[0];
  SkinningPoses poses;
  poses.pose_count = 1;
  poses.joint_count = s.joints.size();
  poses.matrices.resize(poses.joint_count * 12);
  poses.weights = {1.0};
  for (size_t j = 0; j < s.joints.size(); ++j) poses.set_matrix(0, j, g[s.joints[j]] * s.inverse_bind[j]);
  return poses;
}

SkinningPoses pose_from_clip(const Skeleton& skeleton, const AnimationClip& clip, double time) {
  std::vector<NodeTrs> trs;
  clip.sample(skeleton, time, &trs);
  return pose_from_locals(skeleton, trs);
}

std::vector<double> skin(const SkinnedMesh& mesh, const SkinningPoses& poses, size_t pose) {
  const size_t n = mesh.vertex_count();
  std::vector<double> out(n * 3);
  for (size_t v = 0; v < n; ++v) {
    double m[12] = {};
    if (mesh.influence_count == 0) {
      m[0] = m[5] = m[10] = 1;
    }
    for (uint32_t s = 0; s < mesh.influence_count; ++s) {
      const float w = mesh.weights[s][v];
      if (w == 0) continue;
      const float* k = poses.matrix(pose, mesh.joints[s][v]);
      for (int e = 0; e < 12; ++e) m[e] += double(w) * k[e];
    }
    const double p[3] = {mesh.x[v], mesh.y[v], mesh.z[v]};
    for (int r = 0; r < 3; ++r) out[v * 3 + size_t(r)] = m[r * 4] * p[0] + m[r * 4 + 1] * p[1] + m[r * 4 + 2] * p[2] + m[r * 4 + 3];
  }
  return out;
}

double point_triangle_distance_sq(const double p[3], const double a[3], const double b[3], const double c[3]) {
  // Ericson, Real-Time Collision Detection, 5.1.5.
  auto sub = [](const double* x, const double* y, double* o) {
    for (int i = 0; i < 3; ++i) o[i] = x[i] - y[i];
  };
  auto dot = [](const double* x, const double* y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; };
  double ab[3], ac[3], ap[3], q[3];
  sub(b, a, ab);
  sub(c, a, ac);
  sub(p, a, ap);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  auto at = [&](double u, double v) {
    for (int i = 0; i < 3; ++i) q[i] = a[i] + u * ab[i] + v * ac[i];
    double d[3];
    sub(p, q, d);
    return dot(d, d);
  };
  if (d1 <= 0 && d2 <= 0) return at(0, 0);
  double bp[3];
  sub(p, b, bp);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return at(1, 0);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return at(d1 / (d1 - d3), 0);
  double cp[3];
  sub(p, c, cp);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return at(0, 1);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return at(0, d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    for (int i = 0; i < 3; ++i) q[i] = b[i] + w * (c[i] - b[i]);
    double d[3];
    sub(p, q, d);
    return dot(d, d);
  }
  const double denom = 1.0 / (va + vb + vc);
  return at(vb * denom, vc * denom);
}

namespace {

void samples_of(const std::vector<double>& p, const std::vector<uint32_t>& idx, int per_triangle,
                std::vector<double>* out) {
  out->assign(p.begin(), p.end());
  uint64_t state = 12345;
  auto rnd = [&]() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) / 9007199254740992.0;
  };
  for (size_t t = 0; t < idx.size() / 3; ++t) {
    const double* a = &p[idx[t * 3] * 3];
    const double* b = &p[idx[t * 3 + 1] * 3];
    const double* c = &p[idx[t * 3 + 2] * 3];
    for (int i = 0; i < 3; ++i) out->push_back((a[i] + b[i] + c[i]) / 3);
    for (int s = 0; s < per_triangle; ++s) {
      double u = rnd(), v = rnd();
      if (u + v > 1) u = 1 - u, v = 1 - v;
      for (int i = 0; i < 3; ++i) out->push_back(a[i] + u * (b[i] - a[i]) + v * (c[i] - a[i]));
    }
  }
}

void one_side(const std::vector<double>& samples, const std::vector<double>& p, const std::vector<uint32_t>& idx,
              double* max_sq, double* sum_sq, double* sum, size_t* count) {
  for (size_t s = 0; s < samples.size() / 3; ++s) {
    double best = HUGE_VAL;
    for (size_t t = 0; t < idx.size() / 3; ++t)
      best = std::min(best, point_triangle_distance_sq(&samples[s * 3], &p[idx[t * 3] * 3], &p[idx[t * 3 + 1] * 3],
                                                       &p[idx[t * 3 + 2] * 3]));
    *max_sq = std::max(*max_sq, best);
    *sum_sq += best;
    *sum += std::sqrt(best);
    ++*count;
  }
}

}  // namespace

Distance surface_distance(const std::vector<double>& pa, const std::vector<uint32_t>& ia, const std::vector<double>& pb,
                          const std::vector<uint32_t>& ib, int samples_per_triangle) {
  std::vector<double> sa, sb;
  samples_of(pa, ia, samples_per_triangle, &sa);
  samples_of(pb, ib, samples_per_triangle, &sb);
  double max_sq = 0, sum_sq = 0, sum = 0;
  size_t count = 0;
  one_side(sa, pb, ib, &max_sq, &sum_sq, &sum, &count);
  one_side(sb, pa, ia, &max_sq, &sum_sq, &sum, &count);
  Distance d;
  d.hausdorff = std::sqrt(max_sq);
  d.rms = std::sqrt(sum_sq / double(count));
  d.mean = sum / double(count);
  return d;
}

Topology topology(const SkinnedMesh& mesh) {
  std::map<std::tuple<float, float, float>, uint32_t> weld;
  std::vector<uint32_t> id(mesh.vertex_count());
  for (size_t v = 0; v < mesh.vertex_count(); ++v)
    id[v] = weld.emplace(std::make_tuple(mesh.x[v], mesh.y[v], mesh.z[v]), uint32_t(weld.size())).first->second;
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  std::map<std::pair<uint32_t, uint32_t>, int> undirected;
  std::map<std::tuple<uint32_t, uint32_t, uint32_t>, int> faces;
  Topology t;
  for (size_t f = 0; f < mesh.triangle_count(); ++f) {
    uint32_t c[3];
    for (int k = 0; k < 3; ++k) c[k] = id[mesh.indices[f * 3 + size_t(k)]];
    if (c[0] == c[1] || c[1] == c[2] || c[0] == c[2]) {
      ++t.degenerate_triangles;
      continue;
    }
    const uint32_t v0 = mesh.indices[f * 3], v1 = mesh.indices[f * 3 + 1], v2 = mesh.indices[f * 3 + 2];
    const double e1[3] = {double(mesh.x[v1]) - mesh.x[v0], double(mesh.y[v1]) - mesh.y[v0], double(mesh.z[v1]) - mesh.z[v0]};
    const double e2[3] = {double(mesh.x[v2]) - mesh.x[v0], double(mesh.y[v2]) - mesh.y[v0], double(mesh.z[v2]) - mesh.z[v0]};
    const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    if (n[0] * n[0] + n[1] * n[1] + n[2] * n[2] == 0) ++t.degenerate_triangles;
    uint32_t s[3] = {c[0], c[1], c[2]};
    std::sort(s, s + 3);
    if (++faces[std::make_tuple(s[0], s[1], s[2])] == 2) ++t.duplicate_triangles;
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = c[k], b = c[(k + 1) % 3];
      ++directed[{a, b}];
      ++undirected[{std::min(a, b), std::max(a, b)}];
    }
  }
  for (const auto& kv : undirected) {
    if (kv.second > 2) ++t.non_manifold_edges;
    if (kv.second == 1) ++t.border_edges;
  }
  for (const auto& kv : directed)
    if (kv.second > 1) ++t.inconsistent_edges;
  return t;
}

std::string temp_dir(const std::string& name) {
  const std::string root = POSELOD_TEST_TMP;
  mkdir(root.c_str(), 0755);
  const std::string dir = root + "/" + name;
  std::system(("rm -rf '" + dir + "'").c_str());
  mkdir(dir.c_str(), 0755);
  return dir;
}

bool file_exists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

std::vector<std::string> list_dir(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string n = e->d_name;
      if (n != "." && n != "..") names.push_back(n);
    }
    closedir(d);
  }
  std::sort(names.begin(), names.end());
  return names;
}

int run_shell(const std::string& command, std::string* output) {
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return -1;
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), pipe)) > 0) out.append(buf, n);
  const int status = pclose(pipe);
  if (output) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int run_poselod(const std::vector<std::string>& args, std::string* output) {
  std::string cmd = std::string("'") + POSELOD_BIN + "'";
  for (const std::string& a : args) {
    std::string q = "'";
    for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    cmd += " " + q + "'";
  }
  return run_shell(cmd + " 2>&1", output);
}

std::string shared_models() {
  const std::string dir = POSELOD_SHARED_MODELS;
  return file_exists(dir + "/Xbot.glb") ? dir : std::string();
}

}  // namespace test
}  // namespace poselod

// SPDX-License-Identifier: MIT
#include "join_pieces.h"

#include <algorithm>
#include <numeric>

#include "bake_state.h"

namespace poselod {
namespace {

constexpr size_t kMaxJoinedName = 240;  // then " + N more"

// The same space and the same vertex layout: a joined mesh is one SkinnedMesh.
bool can_join(const MeshSource& a, const MeshSource& b) {
  if (a.skin != b.skin || (a.skin < 0 && a.node != b.node)) return false;
  const SkinnedMesh& ga = a.geometry;
  const SkinnedMesh& gb = b.geometry;
  if (ga.influence_count != gb.influence_count || ga.joint_count != gb.joint_count ||
      ga.attributes.size() != gb.attributes.size())
    return false;
  for (size_t k = 0; k < ga.attributes.size(); ++k) {
    const VertexAttribute& x = ga.attributes[k];
    const VertexAttribute& y = gb.attributes[k];
    if (x.name != y.name || x.kind != y.kind || x.component_count != y.component_count) return false;
  }
  return true;
}

uint32_t find_root(std::vector<uint32_t>& parent, uint32_t i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

// Groups of meshes joined by the pairs that can join, each in file order, ordered by first member.
std::vector<std::vector<uint32_t>> join_groups(const ImportedScene& scene, const SharedBorders& borders) {
  std::vector<uint32_t> parent(scene.meshes.size());
  std::iota(parent.begin(), parent.end(), 0u);
  for (const auto& [i, j] : borders.pairs) {
    if (!can_join(scene.meshes[i], scene.meshes[j])) continue;
    const uint32_t a = find_root(parent, i), b = find_root(parent, j);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  std::vector<std::vector<uint32_t>> groups;
  std::vector<uint32_t> group_of(scene.meshes.size(), ~0u);
  for (uint32_t i = 0; i < scene.meshes.size(); ++i) {
    const uint32_t root = find_root(parent, i);  // the smallest index of its group
    if (group_of[root] == ~0u) group_of[root] = uint32_t(groups.size()), groups.emplace_back();
    groups[group_of[root]].push_back(i);
  }
  return groups;
}

// The members' geometry one after the other; material ids offset by the slots before.
MeshSource join_geometry(const std::vector<MeshSource>& meshes, const std::vector<uint32_t>& members,
                         std::vector<uint32_t>* first_slot) {
  const MeshSource& head = meshes[members[0]];
  MeshSource out;
  out.mesh = head.mesh;
  out.skin = head.skin;
  out.node = head.node;
  SkinnedMesh& g = out.geometry;
  g.influence_count = head.geometry.influence_count;
  g.joint_count = head.geometry.joint_count;
  for (const VertexAttribute& a : head.geometry.attributes) g.attributes.push_back({a.name, a.kind, a.component_count, {}});
  for (uint32_t m : members) {
    const MeshSource& src = meshes[m];
    const SkinnedMesh& p = src.geometry;
    const uint32_t base = uint32_t(g.vertex_count()), slot_base = uint32_t(out.slots.size());
    first_slot->push_back(slot_base);
    g.x.insert(g.x.end(), p.x.begin(), p.x.end());
    g.y.insert(g.y.end(), p.y.begin(), p.y.end());
    g.z.insert(g.z.end(), p.z.begin(), p.z.end());
    for (uint32_t s = 0; s < g.influence_count; ++s) {
      g.joints[s].insert(g.joints[s].end(), p.joints[s].begin(), p.joints[s].end());
      g.weights[s].insert(g.weights[s].end(), p.weights[s].begin(), p.weights[s].end());
    }
    for (size_t k = 0; k < g.attributes.size(); ++k)
      g.attributes[k].values.insert(g.attributes[k].values.end(), p.attributes[k].values.begin(),
                                    p.attributes[k].values.end());
    for (uint32_t i : p.indices) g.indices.push_back(base + i);
    for (uint32_t mat : p.materials) g.materials.push_back(slot_base + mat);
    for (PrimitiveSlot slot : src.slots) {
      slot.first_vertex += base;
      out.slots.push_back(std::move(slot));
    }
  }
  return out;
}

// The piece (member index) whose slots hold material id `material`.
size_t piece_of(const std::vector<uint32_t>& first_slot, uint32_t material) {
  return size_t(std::upper_bound(first_slot.begin(), first_slot.end(), material) - first_slot.begin()) - 1;
}

double triangle_area2(const SkinnedMesh& g, size_t t) {
  const uint32_t a = g.indices[t * 3], b = g.indices[t * 3 + 1], c = g.indices[t * 3 + 2];
  const double u[3] = {g.x[b] - g.x[a], g.y[b] - g.y[a], g.z[b] - g.z[a]};
  const double v[3] = {g.x[c] - g.x[a], g.y[c] - g.y[a], g.z[c] - g.z[a]};
  const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  return n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
}

// A joined mesh's pieces' shared-border vertices that are still on an open border once joined
// (they did not weld with their partner): locked as before.
std::vector<uint8_t> unwelded_borders(const MeshSource& joined, const std::vector<uint8_t>& piece_locked) {
  std::vector<uint8_t> locked = open_border_vertices(joined.geometry);
  for (size_t v = 0; v < locked.size(); ++v) locked[v] &= piece_locked[v];
  return locked;
}

// Locks each piece's largest triangle, so that no piece vanishes inside its joined mesh.
void lock_largest_triangles(const MeshSource& joined, const std::vector<uint32_t>& first_slot,
                            std::vector<uint8_t>* locked) {
  const SkinnedMesh& g = joined.geometry;
  std::vector<size_t> largest(first_slot.size(), SIZE_MAX);
  std::vector<double> area(first_slot.size(), -1.0);
  for (size_t t = 0; t < g.triangle_count(); ++t) {
    const size_t piece = piece_of(first_slot, g.materials[t]);
    const double a = triangle_area2(g, t);
    if (a > area[piece]) area[piece] = a, largest[piece] = t;
  }
  for (size_t t : largest)
    if (t != SIZE_MAX)
      for (int c = 0; c < 3; ++c) (*locked)[g.indices[t * 3 + c]] = 1;
}

// A copy of `src` that takes its geometry (src keeps everything else).
MeshSource with_geometry_moved(MeshSource* src) {
  MeshSource out;
  out.mesh = src->mesh;
  out.skin = src->skin;
  out.node = src->node;
  out.slots = src->slots;
  out.untouched_primitives = src->untouched_primitives;
  out.geometry = std::move(src->geometry);
  src->geometry = SkinnedMesh();
  return out;
}

}  // namespace

bool join_pieces(ImportedScene* scene, SharedBorders* borders, JoinedPieces* out) {
  *out = JoinedPieces();
  const std::vector<std::vector<uint32_t>> groups = join_groups(*scene, *borders);
  if (groups.size() == scene->meshes.size()) return false;
  for (const MeshSource& m : scene->meshes) out->file_triangles.push_back(m.geometry.triangle_count());
  std::vector<MeshSource> joined;
  SharedBorders locks;
  for (const std::vector<uint32_t>& members : groups) {
    out->members.push_back(members);
    out->first_slot.emplace_back();
    if (members.size() == 1) {
      joined.push_back(with_geometry_moved(&scene->meshes[members[0]]));
      out->first_slot.back().push_back(0);
      locks.locked.push_back(borders->locked[members[0]]);
      locks.counts.push_back(borders->counts[members[0]]);
      continue;
    }
    joined.push_back(join_geometry(scene->meshes, members, &out->first_slot.back()));
    std::vector<uint8_t> piece_locked;
    for (uint32_t m : members) piece_locked.insert(piece_locked.end(), borders->locked[m].begin(), borders->locked[m].end());
    locks.locked.push_back(unwelded_borders(joined.back(), piece_locked));
    locks.counts.push_back(size_t(std::count(locks.locked.back().begin(), locks.locked.back().end(), 1)));
    lock_largest_triangles(joined.back(), out->first_slot.back(), &locks.locked.back());
  }
  for (MeshSource& m : scene->meshes) m.geometry = SkinnedMesh();  // copied into its joined mesh
  out->file.meshes = std::move(scene->meshes);
  out->file.in_scene = scene->in_scene;
  scene->meshes = std::move(joined);
  *borders = std::move(locks);
  return true;
}

std::string bake_mesh_name(const tinygltf::Model& model, const ImportedScene& scene, const JoinedPieces& joins,
                           size_t k) {
  if (!joins.joined() || joins.members[k].size() == 1) return model.meshes[size_t(scene.meshes[k].mesh)].name;
  const std::vector<uint32_t>& members = joins.members[k];
  std::string name;
  for (size_t p = 0; p < members.size(); ++p) {
    const std::string& piece = model.meshes[size_t(joins.file.meshes[members[p]].mesh)].name;
    if (p > 0 && name.size() + piece.size() > kMaxJoinedName)
      return name + " + " + std::to_string(members.size() - p) + " more";
    name += (p ? " + " : "") + piece;
  }
  return name;
}

std::vector<SkinnedMesh> split_joined(const SkinnedMesh& joined, const JoinedPieces& joins, size_t k) {
  const std::vector<uint32_t>& first = joins.first_slot[k];
  const size_t pieces = first.size();
  std::vector<std::vector<uint32_t>> triangles(pieces);
  for (uint32_t t = 0; t < joined.triangle_count(); ++t) triangles[piece_of(first, joined.materials[t])].push_back(t);
  std::vector<SkinnedMesh> out(pieces);
  std::vector<uint32_t> remap(joined.vertex_count());
  for (size_t p = 0; p < pieces; ++p) {
    SkinnedMesh& m = out[p];
    m.influence_count = joined.influence_count;
    m.joint_count = joined.joint_count;
    // The vertices its triangles use, in vertex order (work in the piece's size, not the mesh's).
    std::vector<uint32_t> used;
    for (uint32_t t : triangles[p]) used.insert(used.end(), &joined.indices[t * 3], &joined.indices[t * 3] + 3);
    std::sort(used.begin(), used.end());
    used.erase(std::unique(used.begin(), used.end()), used.end());
    for (uint32_t i = 0; i < used.size(); ++i) remap[used[i]] = i;
    for (uint32_t v : used) {
      m.x.push_back(joined.x[v]);
      m.y.push_back(joined.y[v]);
      m.z.push_back(joined.z[v]);
      for (uint32_t s = 0; s < m.influence_count; ++s) {
        m.joints[s].push_back(joined.joints[s][v]);
        m.weights[s].push_back(joined.weights[s][v]);
      }
    }
    for (const VertexAttribute& a : joined.attributes) {
      VertexAttribute b{a.name, a.kind, a.component_count, {}};
      b.values.reserve(used.size() * a.component_count);
      for (uint32_t v : used)
        b.values.insert(b.values.end(), a.values.begin() + ptrdiff_t(size_t(v) * a.component_count),
                        a.values.begin() + ptrdiff_t(size_t(v + 1) * a.component_count));
      m.attributes.push_back(std::move(b));
    }
    for (uint32_t t : triangles[p]) {
      for (int c = 0; c < 3; ++c) m.indices.push_back(remap[joined.indices[t * 3 + c]]);
      m.materials.push_back(joined.materials[t] - first[p]);
    }
  }
  return out;
}

PieceOutputs split_results(const tinygltf::Model& model, const JoinedPieces& joins, BakeResults* r) {
  PieceOutputs out;
  const size_t n = joins.file.meshes.size();
  out.simplified.resize(n);
  out.lod_meshes.resize(n);
  out.coverages.resize(n);
  out.lod_errors.resize(n);
  out.removed.assign(n, 0);
  for (size_t k = 0; k < joins.members.size(); ++k) {
    const std::vector<uint32_t>& members = joins.members[k];
    for (size_t p = 0; p < members.size(); ++p) {
      out.coverages[members[p]] = r->coverages[k];
      out.lod_errors[members[p]] = r->lod_errors[k];
    }
    if (members.size() == 1) {
      out.removed[members[0]] = r->reports[k].removed;
      out.simplified[members[0]] = std::move(r->simplified[k]);
      out.lod_meshes[members[0]] = std::move(r->lod_meshes[k]);
      continue;
    }
    std::vector<SkinnedMesh> cut = split_joined(r->simplified[k], joins, k);
    for (size_t p = 0; p < members.size(); ++p) out.simplified[members[p]] = std::move(cut[p]);
    for (const SkinnedMesh& level : r->lod_meshes[k]) {
      cut = split_joined(level, joins, k);
      for (size_t p = 0; p < members.size(); ++p) out.lod_meshes[members[p]].push_back(std::move(cut[p]));
    }
    r->simplified[k] = SkinnedMesh();
    std::vector<SkinnedMesh>().swap(r->lod_meshes[k]);
    MeshReport& rep = r->reports[k];
    rep.pieces.clear();
    for (uint32_t m : members) {
      PieceReport piece;
      piece.name = model.meshes[size_t(joins.file.meshes[m].mesh)].name;
      piece.triangles_before = joins.file_triangles[m];
      const std::vector<SkinnedMesh>& levels = out.lod_meshes[m];
      piece.triangles_after = levels.empty() ? out.simplified[m].triangle_count() : levels.back().triangle_count();
      rep.pieces.push_back(std::move(piece));
    }
  }
  return out;
}

}  // namespace poselod

#include "core/body/rigged_body.hpp"

#include <algorithm>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "core/body/rig_tools.hpp"
#include "core/util/error.hpp"
#include "core/util/file_io.hpp"

namespace tt::body {

namespace fs = std::filesystem;

MakeHumanFiles MakeHumanFiles::in(const fs::path& folder, const std::string& rig) {
  MakeHumanFiles f;
  f.obj = folder / "base.obj";
  f.skeleton = folder / rig;
  f.reference_skeleton = folder / "default.mhskel";
  f.weights = folder / "default_weights.mhw";
  return f;
}

geometry::Mesh read_obj_group(const fs::path& path, const std::string& group, std::vector<int>* source_index,
                              std::vector<geometry::Vec3f>* all_vertices) {
  std::ifstream in(path);
  if (!in) input_error(path.string() + ": cannot open OBJ file");
  std::vector<geometry::Vec3f> v;
  std::vector<std::array<int, 3>> tris;
  std::string line, cur;
  int n = 0;
  bool any_group = false;
  while (std::getline(in, line)) {
    ++n;
    if (line.size() < 2) continue;
    if (line[0] == 'v' && line[1] == ' ') {
      std::istringstream is(line.substr(2));
      float x, y, z;
      if (!(is >> x >> y >> z)) input_error(path.string() + ":" + std::to_string(n) + ": malformed vertex");
      v.emplace_back(x, y, z);
    } else if (line[0] == 'g' && line[1] == ' ') {
      std::istringstream is(line.substr(2));
      is >> cur;
      any_group = any_group || cur == group;
    } else if (line[0] == 'f' && line[1] == ' ' && (group.empty() || cur == group)) {
      std::istringstream is(line.substr(2));
      std::string tok;
      std::vector<int> poly;
      while (is >> tok) {
        int idx = 0;
        try {
          idx = std::stoi(tok.substr(0, tok.find('/')));
        } catch (const std::exception&) {
          input_error(path.string() + ":" + std::to_string(n) + ": malformed face index \"" + tok + "\"");
        }
        idx = idx < 0 ? static_cast<int>(v.size()) + idx : idx - 1;
        if (idx < 0) input_error(path.string() + ":" + std::to_string(n) + ": face index out of range");
        poly.push_back(idx);
      }
      for (size_t i = 2; i < poly.size(); ++i) tris.push_back({poly[0], poly[i - 1], poly[i]});
    }
  }
  if (!group.empty() && !any_group) input_error(path.string() + ": no group \"" + group + "\"");
  std::vector<int> map(v.size(), -1);
  geometry::Mesh m;
  std::vector<int> src;
  for (auto& t : tris) {
    for (int& i : t) {
      if (i >= static_cast<int>(v.size())) input_error(path.string() + ": face index " + std::to_string(i + 1) + " out of range");
      if (map[i] < 0) {
        map[i] = static_cast<int>(m.vertices.size());
        m.vertices.push_back(v[i]);
        src.push_back(i);
      }
      i = map[i];
    }
    m.triangles.push_back(t);
  }
  // Keep the source order of vertices (stable, and easy to compare with per-vertex data).
  std::vector<int> order(src.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return src[a] < src[b]; });
  std::vector<int> inv(order.size());
  geometry::Mesh sorted;
  std::vector<int> src_sorted(src.size());
  sorted.vertices.resize(order.size());
  for (size_t i = 0; i < order.size(); ++i) {
    inv[order[i]] = static_cast<int>(i);
    sorted.vertices[i] = m.vertices[order[i]];
    src_sorted[i] = src[order[i]];
  }
  for (auto t : m.triangles) sorted.triangles.push_back({inv[t[0]], inv[t[1]], inv[t[2]]});
  if (source_index) *source_index = src_sorted;
  if (all_vertices) *all_vertices = v;
  return sorted;
}

namespace {

struct MhRig {
  std::vector<std::string> names;
  std::vector<int> parent;
  std::vector<std::string> head, tail;                 // joint names
  std::vector<std::vector<std::string>> weight_refs;   // weights_reference or reference
  std::map<std::string, std::vector<int>> joints;      // joint -> vertex indices
};

MhRig read_mhskel(const fs::path& path) {
  const auto j = read_json(path);
  MhRig r;
  try {
    const auto& bones = j.at("bones");
    // Parents before children: depth-first from the roots, children in name order.
    std::map<std::string, std::vector<std::string>> kids;
    std::vector<std::string> roots;
    for (auto it = bones.begin(); it != bones.end(); ++it) {
      const auto& p = it.value().at("parent");
      if (p.is_null()) roots.push_back(it.key());
      else kids[p.get<std::string>()].push_back(it.key());
    }
    std::function<void(const std::string&, int)> visit = [&](const std::string& name, int parent) {
      const auto& b = bones.at(name);
      const int me = static_cast<int>(r.names.size());
      r.names.push_back(name);
      r.parent.push_back(parent);
      r.head.push_back(b.at("head").get<std::string>());
      r.tail.push_back(b.at("tail").get<std::string>());
      std::vector<std::string> refs;
      const auto& src = b.contains("weights_reference") ? b.at("weights_reference") : b.value("reference", nlohmann::json::array());
      for (const auto& x : src) {
        const auto s = x.get<std::string>();
        if (std::find(refs.begin(), refs.end(), s) == refs.end()) refs.push_back(s);
      }
      r.weight_refs.push_back(refs);
      for (const auto& c : kids[name]) visit(c, me);
    };
    for (const auto& root : roots) visit(root, -1);
    if (r.names.size() != bones.size()) input_error(path.string() + ": bones with unknown parents");
    for (auto it = j.at("joints").begin(); it != j.at("joints").end(); ++it)
      r.joints[it.key()] = it.value().get<std::vector<int>>();
  } catch (const nlohmann::json::exception& e) {
    input_error(path.string() + ": malformed MakeHuman skeleton (" + e.what() + ")");
  }
  return r;
}

Eigen::Vector3d joint_position(const MhRig& r, const std::string& joint, const std::vector<geometry::Vec3f>& v,
                               const fs::path& path) {
  const auto it = r.joints.find(joint);
  if (it == r.joints.end() || it->second.empty()) input_error(path.string() + ": joint " + joint + " has no vertices");
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i : it->second) {
    if (i < 0 || i >= static_cast<int>(v.size()))
      input_error(path.string() + ": joint " + joint + ": vertex " + std::to_string(i) + " out of range");
    p += v[i].cast<double>();
  }
  return p / static_cast<double>(it->second.size());
}

}  // namespace

RiggedBody load_makehuman(const MakeHumanFiles& files) {
  RiggedBody body;
  std::vector<geometry::Vec3f> all;
  geometry::Mesh mesh = read_obj_group(files.obj, files.group, &body.source_vertex, &all);
  if (mesh.empty()) input_error(files.obj.string() + ": group " + files.group + " has no faces");

  // Decimetres, y up, facing +z -> table frame, feet on z = 0.
  Eigen::Matrix4d W = Eigen::Matrix4d::Identity();
  W.topLeftCorner<3, 3>() << 0.1, 0, 0, 0, 0, -0.1, 0, 0.1, 0;
  float zmin = 1e30f;
  for (const auto& p : mesh.vertices) zmin = std::min(zmin, 0.1f * p.y());
  W(2, 3) = -zmin;
  body.source_to_metres = 0.1;
  body.source_to_table = W;
  const Eigen::Matrix4f Wf = W.cast<float>();
  for (auto& p : all) p = Wf.topLeftCorner<3, 3>() * p + Wf.topRightCorner<3, 1>();
  for (size_t i = 0; i < mesh.vertices.size(); ++i) mesh.vertices[i] = all[body.source_vertex[i]];
  mesh.normals = geometry::vertex_normals(mesh);

  // The rig at the mesh's joints.
  const MhRig rig = read_mhskel(files.skeleton);
  std::vector<Eigen::Vector3d> heads, tails;
  for (size_t b = 0; b < rig.names.size(); ++b) {
    heads.push_back(joint_position(rig, rig.head[b], all, files.skeleton));
    tails.push_back(joint_position(rig, rig.tail[b], all, files.skeleton));
  }
  body.model.skeleton = skeleton_from_joints(rig.names, rig.parent, heads, tails);

  // Weights: the reference rig's bones summed per rig bone (unlisted bones to the nearest listed
  // ancestor), then the 4 strongest kept and renormalised.
  const MhRig ref = read_mhskel(files.reference_skeleton);
  std::map<std::string, int> owner;  // reference bone -> rig bone
  for (size_t b = 0; b < rig.names.size(); ++b)
    for (const auto& r : rig.weight_refs[b]) owner.emplace(r, static_cast<int>(b));
  for (size_t i = 0; i < ref.names.size(); ++i) {
    if (owner.count(ref.names[i])) continue;
    for (int a = ref.parent[i]; a >= 0; a = ref.parent[a])
      if (const auto it = owner.find(ref.names[a]); it != owner.end()) {
        owner[ref.names[i]] = it->second;
        break;
      }
  }
  body.reference_segments.assign(rig.names.size(), {});
  for (size_t i = 0; i < ref.names.size(); ++i)
    if (const auto it = owner.find(ref.names[i]); it != owner.end())
      body.reference_segments[it->second].push_back({joint_position(ref, ref.head[i], all, files.reference_skeleton),
                                                     joint_position(ref, ref.tail[i], all, files.reference_skeleton)});
  for (size_t b = 0; b < rig.names.size(); ++b)
    if (body.reference_segments[b].empty()) body.reference_segments[b].push_back({heads[b], tails[b]});
  const auto wj = read_json(files.weights);
  std::vector<int> compact(all.size(), -1);
  for (size_t i = 0; i < body.source_vertex.size(); ++i) compact[body.source_vertex[i]] = static_cast<int>(i);
  std::vector<std::map<int, double>> acc(mesh.vertices.size());
  try {
    for (auto it = wj.at("weights").begin(); it != wj.at("weights").end(); ++it) {
      const auto o = owner.find(it.key());
      if (o == owner.end()) continue;  // a bone outside the reference rig's tree (none in MakeHuman)
      for (const auto& pair : it.value()) {
        const int v = pair.at(0).get<int>();
        if (v < 0 || v >= static_cast<int>(all.size()))
          input_error(files.weights.string() + ": bone " + it.key() + ": vertex " + std::to_string(v) + " out of range");
        if (compact[v] >= 0) acc[compact[v]][o->second] += pair.at(1).get<double>();
      }
    }
  } catch (const nlohmann::json::exception& e) {
    input_error(files.weights.string() + ": malformed weights (" + e.what() + ")");
  }
  SkinWeights& w = body.model.weights;
  w.bone.assign(mesh.vertices.size(), {-1, -1, -1, -1});
  w.weight.assign(mesh.vertices.size(), {0, 0, 0, 0});
  body.strongest_bone.assign(mesh.vertices.size(), -1);
  int unweighted = 0;
  for (size_t k = 0; k < acc.size(); ++k) {
    std::vector<std::pair<double, int>> list;
    for (const auto& [b, x] : acc[k])
      if (x > 0) list.push_back({x, b});
    if (list.empty()) {
      ++unweighted;
      continue;
    }
    std::sort(list.begin(), list.end(), [](auto a, auto b) { return a.first > b.first || (a.first == b.first && a.second < b.second); });
    body.strongest_bone[k] = list[0].second;
    list.resize(std::min<size_t>(list.size(), kMaxInfluences));
    set_influences(w, k, list);
  }
  if (unweighted > 0)
    input_error(files.weights.string() + ": " + std::to_string(unweighted) + " vertices of group " + files.group +
                " have no weight");
  body.model.rest = std::move(mesh);
  return body;
}

}  // namespace tt::body

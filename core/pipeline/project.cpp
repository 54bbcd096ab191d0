#include "core/pipeline/project.hpp"

#include <cmath>
#include <algorithm>
#include <cstdio>

#include <opencv2/imgcodecs.hpp>

#include "core/geometry/ply_io.hpp"
#include "core/pipeline/settings.hpp"
#include "core/util/error.hpp"
#include "core/util/file_io.hpp"

namespace tt::pipeline {

using nlohmann::json;

fs::path Project::iteration_dir(int k) const {
  char buf[16];
  std::snprintf(buf, sizeof buf, "iter_%02d", k);
  return root / buf;
}



Project create_project(const fs::path& root, const fs::path& capture, const ProjectSettings& settings) {
  Project p;
  p.root = fs::absolute(root);
  p.capture = fs::weakly_canonical(fs::absolute(capture));
  p.settings = settings;
  fs::create_directories(p.root);
  write_json_atomic(p.root / "project.json", {{"format", "turntable-project"},
                                              {"version", 1},
                                              {"capture", p.capture.string()},
                                              {"settings", settings_to_json(settings)}});
  return p;
}

bool is_project_dir(const fs::path& dir) { return fs::exists(dir / "project.json"); }

fs::path default_project_dir(const fs::path& capture) {
  fs::path c = fs::weakly_canonical(fs::absolute(capture));
  return c.parent_path() / (c.filename().string() + ".project");
}

Project open_project(const fs::path& root) {
  const fs::path f = root / "project.json";
  if (!fs::exists(f)) input_error(f.string() + ": missing (not a project folder)");
  const json j = read_json(f);
  return with_json_errors(f, [&] {
    if (!j.is_object() || j.value("format", "") != "turntable-project" || !j.contains("capture"))
      input_error(f.string() + ": not a turntable project (expected format \"turntable-project\" and key \"capture\")");
    Project p;
    p.root = fs::absolute(root);
    p.capture = j["capture"].get<std::string>();
    if (p.capture.is_relative()) p.capture = p.root / p.capture;
    p.settings = settings_from_json(j.value("settings", json::object()), f.string());
    return p;
  });
}

std::string placed_skeleton_text(const PlacedSkeleton& s) {
  const json j = {{"skeleton", body::skeleton_to_json(s.skeleton)},
                  {"pose", body::pose_to_json(s.skeleton, s.pose)},
                  {"source", s.source}};
  return j.dump(2) + "\n";  // as write_json_atomic writes it
}

void save_placed_skeleton(const fs::path& file, const PlacedSkeleton& s) { write_file_atomic(file, placed_skeleton_text(s)); }

namespace {
PlacedSkeleton placed_skeleton_from_json(const json& j, const fs::path& file) {
  PlacedSkeleton s;
  if (!j.contains("skeleton")) input_error(file.string() + ": missing key \"skeleton\"");
  s.skeleton = body::skeleton_from_json(j["skeleton"], file.string());
  s.pose = j.contains("pose") ? body::pose_from_json(s.skeleton, j["pose"], file.string()) : s.skeleton.zero_pose();
  // Angles are degrees: more than a full turn is a file in other units or a broken one. (A pose a
  // little outside the limits is fine: the template's zero pose has straight elbows and knees,
  // just outside their flexion limits, and the fit and the tracking hold the limits.)
  const auto names = s.skeleton.dof_names();
  size_t i = 0;
  for (const auto& b : s.skeleton.bones)
    for (const auto& d : b.dofs) {
      const double v = s.pose[static_cast<Eigen::Index>(i)];
      if (d.type == body::DofType::kRotation && std::abs(v) > 360.0)
        input_error(file.string() + ": pose " + names[i] + " = " + std::to_string(v) + " is more than a full turn (angles are degrees)");
      ++i;
    }
  s.source = j.value("source", "auto");
  return s;
}
}  // namespace

PlacedSkeleton load_placed_skeleton(const fs::path& file) {
  const json j = read_json(file);
  return with_json_errors(file, [&] { return placed_skeleton_from_json(j, file); });
}

void save_skinned_model(const fs::path& dir, const body::SkinnedModel& m) {
  fs::create_directories(dir);
  geometry::write_ply(dir / "rest.ply", m.rest);
  json w = json::array();
  for (size_t k = 0; k < m.weights.size(); ++k) {
    json v = json::array();
    for (int i = 0; i < body::kMaxInfluences; ++i)
      if (m.weights.bone[k][i] >= 0 && m.weights.weight[k][i] > 0) v.push_back({m.weights.bone[k][i], m.weights.weight[k][i]});
    w.push_back(v);
  }
  write_json_atomic(dir / "weights.json", {{"vertices", m.weights.size()}, {"influences", w}});
  write_json_atomic(dir / "skeleton.json", body::skeleton_to_json(m.skeleton));
}

namespace {
/// weights.json's influences for m's vertices and bones.
void read_weights(const fs::path& dir, const json& w, body::SkinnedModel& m) {
  const auto& inf = w.at("influences");
  if (inf.size() != m.rest.vertices.size())
    input_error((dir / "weights.json").string() + ": " + std::to_string(inf.size()) + " weight rows for " +
                std::to_string(m.rest.vertices.size()) + " vertices");
  m.weights.bone.assign(inf.size(), {-1, -1, -1, -1});
  m.weights.weight.assign(inf.size(), {0, 0, 0, 0});
  for (size_t k = 0; k < inf.size(); ++k)
    for (size_t i = 0; i < inf[k].size() && i < static_cast<size_t>(body::kMaxInfluences); ++i) {
      const json& bw = inf[k].at(i);
      if (!bw.is_array() || bw.size() != 2 || !bw[0].is_number_integer() || !bw[1].is_number())
        input_error((dir / "weights.json").string() + ": vertex " + std::to_string(k) + ": expected [bone, weight]");
      const long long b = bw[0].get<long long>();
      if (b < 0 || b >= m.skeleton.bone_count())
        input_error((dir / "weights.json").string() + ": vertex " + std::to_string(k) + ": bone index out of range");
      m.weights.bone[k][i] = static_cast<int>(b);
      m.weights.weight[k][i] = bw[1].get<float>();
    }
}
}  // namespace

body::SkinnedModel load_skinned_model(const fs::path& dir) {
  body::SkinnedModel m;
  m.rest = geometry::read_ply(dir / "rest.ply");
  const fs::path sk = dir / "skeleton.json", wf = dir / "weights.json";
  const json sj = read_json(sk);
  m.skeleton = with_json_errors(sk, [&] { return body::skeleton_from_json(sj, sk.string()); });
  const json w = read_json(wf);
  with_json_errors(wf, [&] { read_weights(dir, w, m); });
  return m;
}

void save_poses(const fs::path& file, const body::Skeleton& s, const std::vector<Eigen::VectorXd>& poses) {
  json frames = json::array();
  for (const auto& p : poses) frames.push_back(body::pose_to_json(s, p));
  write_json_atomic(file, {{"frames", frames}});
}

std::vector<Eigen::VectorXd> load_poses(const fs::path& file, const body::Skeleton& s) {
  const json j = read_json(file);
  return with_json_errors(file, [&] {
    std::vector<Eigen::VectorXd> out;
    if (!j.contains("frames")) input_error(file.string() + ": missing key \"frames\"");
    for (size_t t = 0; t < j["frames"].size(); ++t)
      out.push_back(body::pose_from_json(s, j["frames"][t], file.string() + ": frame " + std::to_string(t)));
    return out;
  });
}

std::optional<FinalModel> load_final_model(const Project& p) {
  const fs::path d = p.path("final");
  if (!fs::exists(d / "rest.ply") || !fs::exists(d / "poses.json")) return std::nullopt;
  FinalModel f;
  f.model = load_skinned_model(d);
  f.poses = load_poses(d / "poses.json", f.model.skeleton);
  return f;
}

void save_texture_atlas(const fs::path& dir, const texture::UvAtlas& atlas, const cv::Mat& texture_bgr) {
  std::vector<float> uv;
  uv.reserve(2 * atlas.uvs.size());
  for (const auto& q : atlas.uvs) uv.push_back(q.x()), uv.push_back(q.y());
  std::vector<int> tri;
  tri.reserve(3 * atlas.triangles.size());
  for (const auto& f : atlas.triangles) tri.insert(tri.end(), f.begin(), f.end());
  write_json_atomic(dir / "atlas.json", {{"texture_size", atlas.texture_size},
                                         {"chart_count", atlas.chart_count},
                                         {"source_vertex", atlas.source_vertex},
                                         {"uvs", uv},
                                         {"triangles", tri}});
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", texture_bgr, png)) throw std::runtime_error("texture: PNG encoding failed");
  write_file_atomic(dir / "texture.png", std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

std::optional<TexturedModel> load_textured_model(const fs::path& dir, const body::SkinnedModel& base) {
  if (!fs::exists(dir / "atlas.json") || !fs::exists(dir / "texture.png")) return std::nullopt;
  const json a = read_json(dir / "atlas.json");
  texture::UvAtlas atlas;
  atlas.texture_size = a.value("texture_size", 0);
  atlas.chart_count = a.value("chart_count", 0);
  atlas.source_vertex = a.at("source_vertex").get<std::vector<int>>();
  const auto uv = a.at("uvs").get<std::vector<float>>();
  const auto tri = a.at("triangles").get<std::vector<int>>();
  const int nv = static_cast<int>(base.rest.vertices.size()), na = static_cast<int>(atlas.source_vertex.size());
  if (uv.size() != 2 * atlas.source_vertex.size() || tri.size() != 3 * base.rest.triangles.size() ||
      !std::all_of(atlas.source_vertex.begin(), atlas.source_vertex.end(), [&](int v) { return v >= 0 && v < nv; }) ||
      !std::all_of(tri.begin(), tri.end(), [&](int v) { return v >= 0 && v < na; }))
    return std::nullopt;
  for (size_t i = 0; i < uv.size(); i += 2) atlas.uvs.emplace_back(uv[i], uv[i + 1]);
  for (size_t f = 0; f < tri.size(); f += 3) atlas.triangles.push_back({tri[f], tri[f + 1], tri[f + 2]});
  TexturedModel t;
  t.texture = cv::imread((dir / "texture.png").string(), cv::IMREAD_COLOR);
  if (t.texture.empty()) return std::nullopt;
  t.model.skeleton = base.skeleton;
  t.model.rest = texture::atlas_mesh(base.rest, atlas);
  for (int s : atlas.source_vertex) {
    t.model.weights.bone.push_back(base.weights.bone[static_cast<size_t>(s)]);
    t.model.weights.weight.push_back(base.weights.weight[static_cast<size_t>(s)]);
  }
  return t;
}

}  // namespace tt::pipeline

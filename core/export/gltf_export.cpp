#include "core/export/gltf_export.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <opencv2/imgcodecs.hpp>
#include <tiny_gltf.h>

#include "core/util/error.hpp"
#include "core/util/file_io.hpp"

namespace tt::export_ {

namespace {

constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;

/// One growing binary buffer with 4-byte aligned buffer views.
struct BinBuilder {
  tinygltf::Model& m;
  std::vector<unsigned char>& data;

  int view(const void* bytes, size_t n, int target) {
    while (data.size() % 4) data.push_back(0);
    tinygltf::BufferView bv;
    bv.buffer = 0;
    bv.byteOffset = data.size();
    bv.byteLength = n;
    if (target) bv.target = target;
    const auto* p = static_cast<const unsigned char*>(bytes);
    data.insert(data.end(), p, p + n);
    m.bufferViews.push_back(bv);
    return static_cast<int>(m.bufferViews.size()) - 1;
  }

  template <typename T>
  int accessor(const std::vector<T>& values, int components, int component_type, int type, int target,
               bool with_bounds, bool normalized = false) {
    tinygltf::Accessor a;
    a.bufferView = view(values.data(), values.size() * sizeof(T), target);
    a.componentType = component_type;
    a.count = values.size() / components;
    a.type = type;
    a.normalized = normalized;
    if (with_bounds) {
      a.minValues.assign(components, 1e300);
      a.maxValues.assign(components, -1e300);
      for (size_t i = 0; i < values.size(); ++i) {
        const double v = static_cast<double>(values[i]);
        a.minValues[i % components] = std::min(a.minValues[i % components], v);
        a.maxValues[i % components] = std::max(a.maxValues[i % components], v);
      }
    }
    m.accessors.push_back(a);
    return static_cast<int>(m.accessors.size()) - 1;
  }
};

/// Rigid decomposition of a local transform T_b R_b into translation + unit quaternion.
void decompose(const Eigen::Matrix4d& L, const std::string& bone, Eigen::Vector3d& t, Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = L.topLeftCorner<3, 3>();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const auto sv = svd.singularValues();
  if (std::abs(sv[0] - 1) > 1e-4 || std::abs(sv[2] - 1) > 1e-4 || R.determinant() < 0)
    input_error("glTF export: the rest offset of bone '" + bone + "' is not a rigid transform");
  t = L.topRightCorner<3, 1>();
  q = Eigen::Quaterniond(svd.matrixU() * svd.matrixV().transpose());
  q.normalize();
}

Eigen::Matrix4d local_transform(const body::Skeleton& s, int b, const Eigen::VectorXd& theta) {
  return s.bones[b].rest_offset * body::local_motion(s.bones[b], theta.data() + s.dof_offset(b));
}

}  // namespace

Eigen::Matrix4d gltf_from_table() {
  Eigen::Matrix4d C = Eigen::Matrix4d::Identity();
  C.topLeftCorner<3, 3>() << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return C;
}

void gltf_vertex_weights(const body::SkinWeights& w, size_t k, std::array<int, 4>& joints, std::array<float, 4>& weights) {
  std::array<std::pair<double, int>, body::kMaxInfluences> inf{};
  int n = 0;
  for (int i = 0; i < body::kMaxInfluences; ++i) {
    const int b = w.bone[k][i];
    const double x = w.weight[k][i];
    if (b < 0 || !(x > 0)) continue;
    int j = 0;
    while (j < n && inf[j].second != b) ++j;
    if (j < n) inf[j].first += x;
    else inf[n++] = {x, b};
  }
  for (int i = 1; i < n; ++i)  // insertion sort: largest weight first, ties by bone
    for (int j = i; j > 0 && (inf[j].first > inf[j - 1].first ||
                              (inf[j].first == inf[j - 1].first && inf[j].second < inf[j - 1].second)); --j)
      std::swap(inf[j], inf[j - 1]);
  joints = {0, 0, 0, 0};
  weights = {0, 0, 0, 0};
  if (n == 0) {
    weights[0] = 1.f;
    return;
  }
  double sum = 0;
  for (int i = 0; i < n; ++i) sum += inf[i].first;
  float fsum = 0;
  for (int i = 0; i < n; ++i) {
    joints[i] = inf[i].second;
    weights[i] = static_cast<float>(inf[i].first / sum);
  }
  for (int i = 1; i < n; ++i) fsum += weights[i];
  weights[0] = 1.f - fsum;  // the largest absorbs the float rounding: the sum is 1 in float
}

namespace {

/// InputError unless the model, its atlas (when has_uv) and the poses fit together.
void check_export_input(const body::SkinnedModel& model, const std::vector<Eigen::VectorXd>& poses,
                        const texture::UvAtlas& atlas, bool has_uv) {
  const body::Skeleton& s = model.skeleton;
  const geometry::Mesh& rest = model.rest;
  s.validate("glTF export");
  const int nb = s.bone_count();
  if (nb == 0) input_error("glTF export: the skeleton has no bones");
  if (rest.vertices.empty() || rest.triangles.empty()) input_error("glTF export: the model's mesh is empty");
  if (model.weights.size() != rest.vertices.size())
    input_error("glTF export: skin weights for " + std::to_string(model.weights.size()) + " vertices, mesh has " +
                std::to_string(rest.vertices.size()));
  if (has_uv && (atlas.triangles.size() != rest.triangles.size() || atlas.source_vertex.size() != atlas.uvs.size()))
    input_error("glTF export: the UV atlas does not belong to this mesh");
  for (size_t t = 0; t < poses.size(); ++t)
    if (poses[t].size() != s.dof_count())
      input_error("glTF export: pose of frame " + std::to_string(t) + " has " + std::to_string(poses[t].size()) +
                  " values, the skeleton " + std::to_string(s.dof_count()));
  for (int b = 0; b < nb; ++b)
    if (s.bones[b].parent >= b) input_error("glTF export: bone '" + s.bones[b].name + "' comes before its parent");
}

/// The mesh's primitive: vertices (seam vertices duplicated by the atlas when has_uv) turned by
/// Cr, normals, UVs, joints and weights, triangles; *vertices and *triangles get their counts.
tinygltf::Primitive mesh_primitive(BinBuilder& bin, const body::SkinnedModel& model, const texture::UvAtlas& atlas,
                                   bool has_uv, const Eigen::Matrix3f& Cr, size_t* vertices, size_t* triangles) {
  const geometry::Mesh& rest = model.rest;
  const int nb = model.skeleton.bone_count();
  const size_t nv = has_uv ? atlas.uvs.size() : rest.vertices.size();
  auto src = [&](size_t i) { return has_uv ? static_cast<size_t>(atlas.source_vertex[i]) : i; };
  const std::vector<geometry::Vec3f> vn = rest.normals.size() == rest.vertices.size() ? rest.normals : geometry::vertex_normals(rest);
  std::vector<float> pos(nv * 3), nrm(nv * 3), uv, wts(nv * 4);
  std::vector<std::uint8_t> j8;
  std::vector<std::uint16_t> j16;
  const bool small_joints = nb <= 256;
  (small_joints ? static_cast<void>(j8.resize(nv * 4)) : static_cast<void>(j16.resize(nv * 4)));
  if (has_uv) uv.resize(nv * 2);
  for (size_t i = 0; i < nv; ++i) {
    const size_t k = src(i);
    if (k >= rest.vertices.size()) input_error("glTF export: atlas vertex " + std::to_string(i) + " has no mesh vertex");
    const Eigen::Vector3f p = Cr * rest.vertices[k];
    Eigen::Vector3f n = Cr * vn[k];
    n = (n.norm() > 1e-12f && n.allFinite()) ? Eigen::Vector3f(n.normalized()) : Eigen::Vector3f(0, 1, 0);
    for (int c = 0; c < 3; ++c) pos[3 * i + c] = p[c], nrm[3 * i + c] = n[c];
    if (has_uv) uv[2 * i] = atlas.uvs[i].x(), uv[2 * i + 1] = atlas.uvs[i].y();
    std::array<int, 4> jj;
    std::array<float, 4> ww;
    gltf_vertex_weights(model.weights, k, jj, ww);
    for (int c = 0; c < 4; ++c) {
      if (jj[c] >= nb) input_error("glTF export: vertex " + std::to_string(k) + " is weighted to bone " + std::to_string(jj[c]) +
                                   " of a " + std::to_string(nb) + "-bone skeleton");
      wts[4 * i + c] = ww[c];
      if (small_joints) j8[4 * i + c] = static_cast<std::uint8_t>(jj[c]);
      else j16[4 * i + c] = static_cast<std::uint16_t>(jj[c]);
    }
  }
  const auto& tris = has_uv ? atlas.triangles : rest.triangles;
  std::vector<std::uint32_t> idx;
  idx.reserve(tris.size() * 3);
  for (const auto& t : tris)
    for (int v : t) idx.push_back(static_cast<std::uint32_t>(v));
  *vertices = nv;
  *triangles = tris.size();

  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] = bin.accessor(pos, 3, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, kArrayBuffer, true);
  prim.attributes["NORMAL"] = bin.accessor(nrm, 3, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, kArrayBuffer, false);
  if (has_uv)
    prim.attributes["TEXCOORD_0"] = bin.accessor(uv, 2, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, kArrayBuffer, false);
  prim.attributes["JOINTS_0"] = small_joints
      ? bin.accessor(j8, 4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_VEC4, kArrayBuffer, false)
      : bin.accessor(j16, 4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, kArrayBuffer, false);
  prim.attributes["WEIGHTS_0"] = bin.accessor(wts, 4, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, kArrayBuffer, false);
  prim.indices = bin.accessor(idx, 1, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, kElementArrayBuffer, false);
  return prim;
}

/// The material, with the embedded base-colour texture when there are UVs and a texture;
/// returns the seconds the PNG encoding took.
double add_material(BinBuilder& bin, tinygltf::Model& m, const cv::Mat& texture_bgr, bool has_uv, const GltfOptions& opt) {
  tinygltf::Material mat;
  mat.name = opt.name + "_material";
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 1.0;
  double png_s = 0;
  if (has_uv && !texture_bgr.empty()) {
    if (texture_bgr.type() != CV_8UC3) input_error("glTF export: the texture must be an 8-bit BGR image");
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<unsigned char> png;
    cv::imencode(".png", texture_bgr, png, {cv::IMWRITE_PNG_COMPRESSION, std::clamp(opt.png_compression, 0, 9)});
    png_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    tinygltf::Image img;
    img.name = opt.name + "_basecolor";
    img.mimeType = "image/png";
    img.bufferView = bin.view(png.data(), png.size(), 0);
    m.images.push_back(img);
    tinygltf::Sampler smp;
    smp.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    smp.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
    smp.wrapS = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    smp.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    m.samplers.push_back(smp);
    tinygltf::Texture tex;
    tex.sampler = 0;
    tex.source = 0;
    m.textures.push_back(tex);
    mat.pbrMetallicRoughness.baseColorTexture.index = 0;
  } else {
    mat.pbrMetallicRoughness.baseColorFactor = {0.7, 0.7, 0.7, 1.0};
  }
  m.materials.push_back(mat);
  return png_s;
}

/// Nodes: bones 0..nb-1 (rest TRS), the table-frame node (turn C, y up) above the root bones,
/// the mesh node (a scene root: skinned meshes ignore their parents' transforms); the skin.
void add_skeleton(BinBuilder& bin, tinygltf::Model& m, const body::Skeleton& s, const Eigen::Matrix4d& C, const std::string& name) {
  const int nb = s.bone_count();
  const Eigen::VectorXd zero = s.zero_pose();
  for (int b = 0; b < nb; ++b) {
    tinygltf::Node node;
    node.name = s.bones[b].name;
    Eigen::Vector3d t;
    Eigen::Quaterniond q;
    decompose(local_transform(s, b, zero), s.bones[b].name, t, q);
    if (t.norm() > 0) node.translation = {t.x(), t.y(), t.z()};
    if (std::abs(q.w()) < 1.0 - 1e-15) node.rotation = {q.x(), q.y(), q.z(), q.w()};
    for (int c : s.children(b)) node.children.push_back(c);
    m.nodes.push_back(node);
  }
  {
    tinygltf::Node node;
    node.name = "table_frame_z_up";
    const Eigen::Quaterniond q(Eigen::Matrix3d(C.topLeftCorner<3, 3>()));
    node.rotation = {q.x(), q.y(), q.z(), q.w()};
    for (int b = 0; b < nb; ++b)
      if (s.bones[b].parent < 0) node.children.push_back(b);
    m.nodes.push_back(node);
  }
  {
    tinygltf::Node node;
    node.name = name;
    node.mesh = 0;
    node.skin = 0;
    m.nodes.push_back(node);
  }
  // Skin: IBM_b = (C M̂_b)^-1, column-major.
  const auto Mhat = body::forward_kinematics(s, zero);
  std::vector<float> ibm(16 * nb);
  for (int b = 0; b < nb; ++b) {
    Eigen::Matrix4d inv = (C * Mhat[b]).inverse();
    inv.row(3) << 0, 0, 0, 1;
    for (int c = 0; c < 16; ++c) ibm[16 * b + c] = static_cast<float>(inv(c % 4, c / 4));
  }
  tinygltf::Skin skin;
  skin.name = name + "_skin";
  skin.inverseBindMatrices = bin.accessor(ibm, 16, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4, 0, false);
  skin.skeleton = nb;  // the table-frame node
  for (int b = 0; b < nb; ++b) skin.joints.push_back(b);
  m.skins.push_back(skin);
}

/// The animation: one keyframe per frame of each moving bone; returns the frames written (0
/// when no bone moves).
int add_animation(BinBuilder& bin, tinygltf::Model& m, const body::Skeleton& s, const std::vector<Eigen::VectorXd>& poses,
                  const GltfOptions& opt) {
  if (!(opt.fps > 0)) input_error("glTF export: fps must be positive");
  const int nb = s.bone_count();
  const int frames = static_cast<int>(poses.size());
  std::vector<float> times(frames);
  for (int k = 0; k < frames; ++k) times[k] = static_cast<float>(k / opt.fps);
  const int input = bin.accessor(times, 1, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, 0, true);
  tinygltf::Animation anim;
  anim.name = "tracked_motion";
  for (int b = 0; b < nb; ++b) {
    bool rot = false, trans = false;
    for (const auto& d : s.bones[b].dofs) (d.type == body::DofType::kRotation ? rot : trans) = true;
    if (!rot && !trans) continue;
    std::vector<float> r, t;
    Eigen::Quaterniond prev(1, 0, 0, 0);
    for (int k = 0; k < frames; ++k) {
      Eigen::Vector3d tv;
      Eigen::Quaterniond q;
      decompose(local_transform(s, b, poses[k]), s.bones[b].name, tv, q);
      if (!tv.allFinite() || !q.coeffs().allFinite())
        input_error("glTF export: pose of frame " + std::to_string(k) + " is not finite at bone '" + s.bones[b].name + "'");
      if (k > 0 && q.dot(prev) < 0) q.coeffs() = -q.coeffs();  // shortest-path interpolation
      prev = q;
      r.insert(r.end(), {static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()), static_cast<float>(q.w())});
      t.insert(t.end(), {static_cast<float>(tv.x()), static_cast<float>(tv.y()), static_cast<float>(tv.z())});
    }
    auto channel = [&](const std::vector<float>& out, int comps, int type, const char* path) {
      tinygltf::AnimationSampler smp;
      smp.input = input;
      smp.output = bin.accessor(out, comps, TINYGLTF_COMPONENT_TYPE_FLOAT, type, 0, false);
      smp.interpolation = "LINEAR";
      anim.samplers.push_back(smp);
      tinygltf::AnimationChannel ch;
      ch.sampler = static_cast<int>(anim.samplers.size()) - 1;
      ch.target_node = b;
      ch.target_path = path;
      anim.channels.push_back(ch);
    };
    if (rot) channel(r, 4, TINYGLTF_TYPE_VEC4, "rotation");
    if (trans) channel(t, 3, TINYGLTF_TYPE_VEC3, "translation");
  }
  if (anim.channels.empty()) return 0;
  m.animations.push_back(anim);
  return frames;
}

}  // namespace

std::string glb_bytes(const body::SkinnedModel& model, const std::vector<Eigen::VectorXd>& poses,
                      const texture::UvAtlas& atlas, const cv::Mat& texture_bgr, const GltfOptions& opt, GltfStats* stats) {
  const bool has_uv = !atlas.uvs.empty();
  check_export_input(model, poses, atlas, has_uv);
  const body::Skeleton& s = model.skeleton;
  const int nb = s.bone_count();
  const Eigen::Matrix4d C = gltf_from_table();
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "Turntable Studio";
  m.buffers.resize(1);
  BinBuilder bin{m, m.buffers[0].data};

  size_t nv = 0, ntri = 0;
  tinygltf::Primitive prim = mesh_primitive(bin, model, atlas, has_uv, C.topLeftCorner<3, 3>().cast<float>(), &nv, &ntri);
  const double png_s = add_material(bin, m, texture_bgr, has_uv, opt);
  prim.material = 0;
  tinygltf::Mesh mesh;
  mesh.name = opt.name;
  mesh.primitives.push_back(prim);
  m.meshes.push_back(mesh);
  add_skeleton(bin, m, s, C, opt.name);
  const int table_node = nb, mesh_node = nb + 1;
  const int frames = opt.animation && !poses.empty() ? add_animation(bin, m, s, poses, opt) : 0;

  tinygltf::Scene scene;
  scene.name = opt.name;
  scene.nodes = {mesh_node, table_node};
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  while (m.buffers[0].data.size() % 4) m.buffers[0].data.push_back(0);

  std::ostringstream os;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&m, os, false, true)) throw std::runtime_error("glTF export: tinygltf failed to serialise");
  std::string out = os.str();
  if (stats) {
    stats->bytes = out.size();
    stats->vertices = static_cast<int>(nv);
    stats->triangles = static_cast<int>(ntri);
    stats->joints = nb;
    stats->frames = frames;
    stats->png_seconds = png_s;
  }
  return out;
}

GltfStats export_glb(const body::SkinnedModel& model, const std::vector<Eigen::VectorXd>& poses, const texture::UvAtlas& atlas,
                     const cv::Mat& texture_bgr, const fs::path& path, const GltfOptions& options) {
  GltfStats st;
  const std::string bytes = glb_bytes(model, poses, atlas, texture_bgr, options, &st);
  write_file_atomic(path, bytes);
  return st;
}

}  // namespace tt::export_

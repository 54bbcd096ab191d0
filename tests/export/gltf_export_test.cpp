// glTF export: Khronos validator, re-import through tinygltf and assimp (counts, weights,
// animation frames, and the skinned vertices the file describes against our LBS), OBJ/PLY,
// and the export time of a 30k-triangle model with a 2048^2 texture.
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>

#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <tiny_gltf.h>

#include "core/export/gltf_export.hpp"
#include "core/export/mesh_export.hpp"
#include "core/texture/atlas_raster.hpp"
#include "core/util/error.hpp"
#include "tests/test_support.hpp"
#include "tests/export/validator.hpp"
#include "tests/texture/textured_fixture.hpp"

using namespace tt;
namespace fs = std::filesystem;

namespace {

constexpr int kFrames = 9;

/// The albedo painted straight into the atlas (texel -> surface point -> vertex colours).
cv::Mat paint_texture(const body::SkinnedModel& m, const texture::UvAtlas& atlas) {
  const auto r = texture::rasterize_atlas(atlas);
  cv::Mat tex(atlas.texture_size, atlas.texture_size, CV_8UC3, cv::Scalar(128, 128, 128));
  for (size_t i = 0; i < r.count(); ++i) {
    const auto& t = m.rest.triangles[r.triangle[i]];
    Eigen::Vector3f c = Eigen::Vector3f::Zero();
    for (int j = 0; j < 3; ++j)
      c += r.bary[i][j] * Eigen::Vector3f(m.rest.colors[t[j]][0], m.rest.colors[t[j]][1], m.rest.colors[t[j]][2]);
    tex.at<cv::Vec3b>(r.texel[i] / atlas.texture_size, r.texel[i] % atlas.texture_size) =
        cv::Vec3b(static_cast<uchar>(c[2]), static_cast<uchar>(c[1]), static_cast<uchar>(c[0]));
  }
  return tex;
}

struct Demo {
  body::SkinnedModel model;
  std::vector<Eigen::VectorXd> poses;
  texture::UvAtlas atlas;
  cv::Mat texture;
};

const Demo& demo() {
  static const Demo d = [] {
    Demo d;
    d.model = test::fixture_model(0.03);
    d.poses = test::fixture_poses(d.model.skeleton, kFrames);
    texture::AtlasOptions o;
    o.texture_size = 256;
    d.atlas = texture::build_uv_atlas(d.model.rest, o);
    d.texture = paint_texture(d.model, d.atlas);
    return d;
  }();
  return d;
}

template <typename T>
const T* accessor_data(const tinygltf::Model& m, int acc) {
  const auto& a = m.accessors[acc];
  const auto& v = m.bufferViews[a.bufferView];
  return reinterpret_cast<const T*>(m.buffers[v.buffer].data.data() + v.byteOffset + a.byteOffset);
}

Eigen::Matrix4d trs(const std::vector<double>& t, const std::vector<double>& r) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (r.size() == 4) m.topLeftCorner<3, 3>() = Eigen::Quaterniond(r[3], r[0], r[1], r[2]).toRotationMatrix();
  if (t.size() == 3) m.topRightCorner<3, 1>() << t[0], t[1], t[2];
  return m;
}

}  // namespace

TEST(GltfExport, ValidatorReportsNoErrorsOrWarnings) {
  const Demo& d = demo();
  test::TempDir dir;
  const auto st = export_::export_glb(d.model, d.poses, d.atlas, d.texture, dir / "model.glb");
  std::printf("glb: %zu bytes, %d vertices, %d triangles, %d joints, %d frames\n", st.bytes, st.vertices, st.triangles,
              st.joints, st.frames);
  const auto st2 = export_::export_glb(d.model, d.poses, d.atlas, d.texture, dir / "still.glb", {.animation = false});
  EXPECT_EQ(st2.frames, 0);
  for (const char* f : {"model.glb", "still.glb"}) {
    nlohmann::json rep;
    std::string why;
    if (!test::run_gltf_validator(dir / f, rep, why)) GTEST_SKIP() << "glTF validator skipped: " << why;
    std::printf("validator %s: %d errors, %d warnings, %d infos, %d hints\n", f, rep["errors"].get<int>(),
                rep["warnings"].get<int>(), rep["infos"].get<int>(), rep["hints"].get<int>());
    for (const auto& m : rep["messages"]) std::printf("  %s\n", m.get<std::string>().c_str());
    EXPECT_EQ(rep["errors"].get<int>(), 0);
    EXPECT_EQ(rep["warnings"].get<int>(), 0);
  }
}

TEST(GltfExport, TinygltfReimportReproducesTheSkinnedModel) {
  const Demo& d = demo();
  test::TempDir dir;
  export_::export_glb(d.model, d.poses, d.atlas, d.texture, dir / "model.glb");
  tinygltf::Model m;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&m, &err, &warn, (dir / "model.glb").string())) << err;
  ASSERT_EQ(m.meshes.size(), 1u);
  const auto& prim = m.meshes[0].primitives[0];
  const int nv = static_cast<int>(m.accessors[prim.attributes.at("POSITION")].count);
  EXPECT_EQ(nv, d.atlas.vertex_count());
  ASSERT_EQ(m.skins.size(), 1u);
  const int nb = d.model.skeleton.bone_count();
  EXPECT_EQ(static_cast<int>(m.skins[0].joints.size()), nb);
  ASSERT_EQ(m.images.size(), 1u);
  EXPECT_EQ(m.images[0].width, d.atlas.texture_size);
  ASSERT_EQ(m.animations.size(), 1u);
  const int input = m.animations[0].samplers[0].input;
  EXPECT_EQ(static_cast<int>(m.accessors[input].count), kFrames);

  const float* w = accessor_data<float>(m, prim.attributes.at("WEIGHTS_0"));
  const std::uint8_t* j = accessor_data<std::uint8_t>(m, prim.attributes.at("JOINTS_0"));
  const float* pos = accessor_data<float>(m, prim.attributes.at("POSITION"));
  double worst = 0;
  for (int i = 0; i < nv; ++i) worst = std::max(worst, std::abs(w[4 * i] + w[4 * i + 1] + w[4 * i + 2] + w[4 * i + 3] - 1.0));
  EXPECT_LT(worst, 1.0 / 255);

  // Skin the file's vertices at frame k the glTF way (joint globals from the animated node TRS,
  // times the IBMs) and compare with our LBS (Eq. 2) of the same frame turned to y up.
  const float* ibm = accessor_data<float>(m, m.skins[0].inverseBindMatrices);
  const Eigen::Matrix4d C = export_::gltf_from_table();
  for (int k : {0, kFrames / 2, kFrames - 1}) {
    std::vector<std::vector<double>> T(m.nodes.size()), R(m.nodes.size());
    for (size_t n = 0; n < m.nodes.size(); ++n) T[n] = m.nodes[n].translation, R[n] = m.nodes[n].rotation;
    for (const auto& ch : m.animations[0].channels) {
      const auto& smp = m.animations[0].samplers[ch.sampler];
      const float* out = accessor_data<float>(m, smp.output);
      if (ch.target_path == "rotation") R[ch.target_node] = {out[4 * k], out[4 * k + 1], out[4 * k + 2], out[4 * k + 3]};
      if (ch.target_path == "translation") T[ch.target_node] = {out[3 * k], out[3 * k + 1], out[3 * k + 2]};
    }
    std::vector<Eigen::Matrix4d> G(m.nodes.size(), Eigen::Matrix4d::Identity());
    std::vector<int> parent(m.nodes.size(), -1);
    for (size_t n = 0; n < m.nodes.size(); ++n)
      for (int c : m.nodes[n].children) parent[c] = static_cast<int>(n);
    std::function<Eigen::Matrix4d(int)> global = [&](int n) -> Eigen::Matrix4d {
      const Eigen::Matrix4d L = trs(T[n], R[n]);
      return parent[n] < 0 ? L : Eigen::Matrix4d(global(parent[n]) * L);
    };
    std::vector<Eigen::Matrix4d> J(nb);
    for (int b = 0; b < nb; ++b) {
      Eigen::Matrix4d inv;
      for (int c = 0; c < 16; ++c) inv(c % 4, c / 4) = ibm[16 * b + c];
      J[b] = global(m.skins[0].joints[b]) * inv;
    }
    const geometry::Mesh posed = body::pose_mesh(d.model, d.poses[k]);
    double err_m = 0;
    for (int i = 0; i < nv; i += 7) {
      Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
      for (int c = 0; c < 4; ++c) A += w[4 * i + c] * J[j[4 * i + c]];
      const Eigen::Vector4d p = A * Eigen::Vector4d(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2], 1);
      const Eigen::Vector3d ours = (C * posed.vertices[d.atlas.source_vertex[i]].cast<double>().homogeneous()).head<3>();
      err_m = std::max(err_m, (p.head<3>() - ours).norm());
    }
    std::printf("frame %d: glTF skinning vs our LBS, max vertex distance %.2e m\n", k, err_m);
    EXPECT_LT(err_m, 1e-4);
  }
}

TEST(GltfExport, AssimpReimportCounts) {
  const Demo& d = demo();
  test::TempDir dir;
  export_::export_glb(d.model, d.poses, d.atlas, d.texture, dir / "model.glb");
  Assimp::Importer imp;
  const aiScene* sc = imp.ReadFile((dir / "model.glb").string(), 0);
  ASSERT_TRUE(sc) << imp.GetErrorString();
  ASSERT_EQ(sc->mNumMeshes, 1u);
  EXPECT_EQ(static_cast<int>(sc->mMeshes[0]->mNumVertices), d.atlas.vertex_count());
  EXPECT_EQ(static_cast<int>(sc->mMeshes[0]->mNumBones), d.model.skeleton.bone_count());
  double worst = 0;
  std::vector<double> sum(sc->mMeshes[0]->mNumVertices, 0.0);
  for (unsigned b = 0; b < sc->mMeshes[0]->mNumBones; ++b)
    for (unsigned k = 0; k < sc->mMeshes[0]->mBones[b]->mNumWeights; ++k)
      sum[sc->mMeshes[0]->mBones[b]->mWeights[k].mVertexId] += sc->mMeshes[0]->mBones[b]->mWeights[k].mWeight;
  for (double s : sum) worst = std::max(worst, std::abs(s - 1));
  EXPECT_LT(worst, 1.0 / 255);
  ASSERT_EQ(sc->mNumAnimations, 1u);
  ASSERT_GT(sc->mAnimations[0]->mNumChannels, 0u);
  for (unsigned c = 0; c < sc->mAnimations[0]->mNumChannels; ++c)
    EXPECT_EQ(static_cast<int>(sc->mAnimations[0]->mChannels[c]->mNumRotationKeys), kFrames);
}

TEST(MeshExport, ObjAndPlyThroughAssimp) {
  const Demo& d = demo();
  test::TempDir dir;
  const geometry::Mesh mesh = texture::atlas_mesh(d.model.rest, d.atlas);
  export_::export_mesh(mesh, dir / "model.obj", d.texture);
  export_::export_mesh(mesh, dir / "model.ply");
  EXPECT_TRUE(fs::exists(dir / "model.mtl"));
  EXPECT_TRUE(fs::exists(dir / "model.png"));
  for (const char* f : {"model.obj", "model.ply"}) {
    Assimp::Importer imp;
    const aiScene* sc = imp.ReadFile((dir / f).string(), 0);
    ASSERT_TRUE(sc) << f << ": " << imp.GetErrorString();
    ASSERT_EQ(sc->mNumMeshes, 1u);
    EXPECT_EQ(sc->mMeshes[0]->mNumFaces, mesh.triangles.size()) << f;
    EXPECT_TRUE(sc->mMeshes[0]->HasTextureCoords(0)) << f;
    if (std::string(f) == "model.ply") {
      EXPECT_EQ(sc->mMeshes[0]->mNumVertices, mesh.vertices.size());
    }
  }
  EXPECT_THROW(export_::export_mesh(mesh, dir / "model.stl"), InputError);
}

TEST(GltfExport, BadInputIsReported) {
  const Demo& d = demo();
  test::TempDir dir;
  auto poses = d.poses;
  poses[2].resize(3);
  EXPECT_THROW(export_::export_glb(d.model, poses, d.atlas, d.texture, dir / "x.glb"), InputError);
  body::SkinnedModel bad = d.model;
  bad.weights.bone.pop_back();
  bad.weights.weight.pop_back();
  EXPECT_THROW(export_::export_glb(bad, d.poses, d.atlas, d.texture, dir / "x.glb"), InputError);
  EXPECT_FALSE(fs::exists(dir / "x.glb"));
}

TEST(GltfExport, ThirtyThousandTrianglesWith2048TextureTiming) {
  const auto model = test::fixture_model(0.026);
  const auto poses = test::fixture_poses(model.skeleton, 36);
  texture::AtlasOptions o;
  o.texture_size = 2048;
  const auto t0 = std::chrono::steady_clock::now();
  const auto atlas = texture::build_uv_atlas(model.rest, o);
  const auto t1 = std::chrono::steady_clock::now();
  cv::Mat tex(2048, 2048, CV_8UC3);
  cv::randu(tex, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::GaussianBlur(tex, tex, cv::Size(9, 9), 3);  // texture-like content (not pure noise) for PNG
  test::TempDir dir;
  const auto t2 = std::chrono::steady_clock::now();
  const auto st = export_::export_glb(model, poses, atlas, tex, dir / "big.glb");
  const auto t3 = std::chrono::steady_clock::now();
  const double atlas_s = std::chrono::duration<double>(t1 - t0).count(), export_s = std::chrono::duration<double>(t3 - t2).count();
  std::printf("export benchmark: %d triangles, 2048^2 texture, %d frames: export_glb %.3f s (PNG %.3f s), %.1f MB; "
              "atlas %.3f s; criterion < 3 s\n",
              st.triangles, st.frames, export_s, st.png_seconds, st.bytes / 1e6, atlas_s);
  EXPECT_GT(st.triangles, 25000);
  EXPECT_LT(st.triangles, 40000);
}

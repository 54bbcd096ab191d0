#include "core/export/mesh_export.hpp"

#include <algorithm>
#include <random>
#include <string>

#include <assimp/Exporter.hpp>
#include <assimp/material.h>
#include <assimp/scene.h>
#include <opencv2/imgcodecs.hpp>

#include "core/util/error.hpp"

namespace tt::export_ {

void export_mesh(const geometry::Mesh& mesh, const fs::path& path, const cv::Mat& texture_bgr, const MeshExportOptions& opt) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  std::string format;
  if (ext == ".obj") format = "obj";
  else if (ext == ".ply") format = "plyb";
  else input_error("mesh export: " + path.string() + ": unknown extension (expected .obj or .ply)");
  if (mesh.vertices.empty() || mesh.triangles.empty()) input_error("mesh export: " + path.string() + ": the mesh is empty");
  const bool uvs = mesh.uvs.size() == mesh.vertices.size();
  const bool nrm = mesh.normals.size() == mesh.vertices.size();
  const bool textured = uvs && !texture_bgr.empty() && format == "obj";

  auto* scene = new aiScene();
  aiScene& sc = *scene;
  struct Guard {
    aiScene* s;
    ~Guard() { delete s; }
  } guard{scene};
  sc.mRootNode = new aiNode();
  sc.mRootNode->mName = aiString(std::string("turntable_model"));
  sc.mRootNode->mMeshes = new unsigned int[1]{0};
  sc.mRootNode->mNumMeshes = 1;
  sc.mMaterials = new aiMaterial*[1];
  sc.mMaterials[0] = new aiMaterial();
  sc.mNumMaterials = 1;
  const std::string stem = path.stem().string();
  {
    aiString name(stem + "_material");
    sc.mMaterials[0]->AddProperty(&name, AI_MATKEY_NAME);
    const aiColor3D grey(0.8f, 0.8f, 0.8f);
    sc.mMaterials[0]->AddProperty(&grey, 1, AI_MATKEY_COLOR_DIFFUSE);
    if (textured) {
      aiString tex(stem + ".png");
      sc.mMaterials[0]->AddProperty(&tex, AI_MATKEY_TEXTURE_DIFFUSE(0));
    }
  }
  sc.mMeshes = new aiMesh*[1];
  sc.mMeshes[0] = new aiMesh();
  sc.mNumMeshes = 1;
  aiMesh& am = *sc.mMeshes[0];
  am.mName = aiString(stem);
  am.mMaterialIndex = 0;
  am.mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  const unsigned nv = static_cast<unsigned>(mesh.vertices.size());
  am.mNumVertices = nv;
  am.mVertices = new aiVector3D[nv];
  if (nrm) am.mNormals = new aiVector3D[nv];
  if (uvs) {
    am.mTextureCoords[0] = new aiVector3D[nv];
    am.mNumUVComponents[0] = 2;
  }
  auto conv = [&](const geometry::Vec3f& p) {
    return opt.y_up ? aiVector3D(p.x(), p.z(), -p.y()) : aiVector3D(p.x(), p.y(), p.z());
  };
  for (unsigned i = 0; i < nv; ++i) {
    am.mVertices[i] = conv(mesh.vertices[i]);
    if (nrm) am.mNormals[i] = conv(mesh.normals[i]);
    if (uvs) am.mTextureCoords[0][i] = aiVector3D(mesh.uvs[i].x(), 1.f - mesh.uvs[i].y(), 0.f);
  }
  const unsigned nf = static_cast<unsigned>(mesh.triangles.size());
  am.mNumFaces = nf;
  am.mFaces = new aiFace[nf];
  for (unsigned f = 0; f < nf; ++f) {
    am.mFaces[f].mNumIndices = 3;
    am.mFaces[f].mIndices = new unsigned int[3];
    for (int j = 0; j < 3; ++j) {
      const int v = mesh.triangles[f][j];
      if (v < 0 || v >= static_cast<int>(nv)) input_error("mesh export: triangle " + std::to_string(f) + " has an index out of range");
      am.mFaces[f].mIndices[j] = static_cast<unsigned>(v);
    }
  }

  // Export into a fresh temporary folder beside the target, then rename each file into place.
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  fs::create_directories(dir);
  std::random_device rd;
  const fs::path tmp = dir / (".tt_export_" + std::to_string(rd()) + std::to_string(rd()));
  fs::create_directories(tmp);
  struct TmpGuard {
    fs::path p;
    ~TmpGuard() {
      std::error_code ec;
      fs::remove_all(p, ec);
    }
  } tmp_guard{tmp};
  Assimp::Exporter exporter;
  const fs::path out = tmp / path.filename();
  if (exporter.Export(scene, format, out.string()) != AI_SUCCESS)
    throw std::runtime_error("mesh export: assimp failed to write " + path.string() + ": " + exporter.GetErrorString());
  if (textured && !cv::imwrite((tmp / (stem + ".png")).string(), texture_bgr))
    throw std::runtime_error("mesh export: could not write the texture " + (tmp / (stem + ".png")).string());
  for (const auto& e : fs::directory_iterator(tmp)) fs::rename(e.path(), dir / e.path().filename());
}

}  // namespace tt::export_

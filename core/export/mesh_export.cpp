#include "core/export/mesh_export.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <assimp/Exporter.hpp>
#include <assimp/IOStream.hpp>
#include <assimp/IOSystem.hpp>
#include <assimp/material.h>
#include <assimp/scene.h>
#include <opencv2/imgcodecs.hpp>

#include "core/util/error.hpp"
#include "core/util/file_io.hpp"

namespace tt::export_ {

namespace {

// Assimp's exporters ignore the results of their writes, so a full disk left a cut file and a
// success. These streams keep the first failed write or close in *first_error (an exporter may
// close a stream by deleting it); the export is then an error.
class CheckedStream final : public Assimp::IOStream {
 public:
  CheckedStream(FILE* f, std::string path, std::string* first_error) : f_(f), path_(std::move(path)), first_(first_error) {}
  ~CheckedStream() override { close(); }
  size_t Read(void* buf, size_t size, size_t count) override { return std::fread(buf, size, count, f_); }
  size_t Write(const void* buf, size_t size, size_t count) override {
    const size_t n = std::fwrite(buf, size, count, f_);
    if (n != count) fail();
    return n;
  }
  aiReturn Seek(size_t offset, aiOrigin origin) override {
    const int whence = origin == aiOrigin_SET ? SEEK_SET : origin == aiOrigin_CUR ? SEEK_CUR : SEEK_END;
    return std::fseek(f_, static_cast<long>(offset), whence) == 0 ? aiReturn_SUCCESS : aiReturn_FAILURE;
  }
  size_t Tell() const override { return static_cast<size_t>(std::ftell(f_)); }
  size_t FileSize() const override {
    const long at = std::ftell(f_);
    std::fseek(f_, 0, SEEK_END);
    const long end = std::ftell(f_);
    std::fseek(f_, at, SEEK_SET);
    return static_cast<size_t>(end);
  }
  void Flush() override {
    if (std::fflush(f_) != 0) fail();
  }
  void close() {
    if (f_ && std::fclose(f_) != 0) fail();
    f_ = nullptr;
  }

 private:
  void fail() {
    if (first_->empty()) *first_ = path_ + ": writing failed (" + std::strerror(errno ? errno : EIO) + "; is the disk full?)";
  }
  FILE* f_;
  std::string path_;
  std::string* first_;
};

// Plain files through CheckedStream; the first failure of any of them is kept in *error.
class CheckedIo final : public Assimp::IOSystem {
 public:
  explicit CheckedIo(std::string* error) : error_(error) {}
  bool Exists(const char* file) const override { return fs::exists(file); }
  char getOsSeparator() const override { return '/'; }
  Assimp::IOStream* Open(const char* file, const char* mode) override {
    errno = 0;
    FILE* f = std::fopen(file, mode);
    if (!f) note(std::string(file) + ": cannot write (" + std::strerror(errno ? errno : EACCES) + ")");
    return f ? new CheckedStream(f, file, error_) : nullptr;
  }
  void Close(Assimp::IOStream* s) override { delete s; }

 private:
  void note(const std::string& e) {
    if (error_->empty()) *error_ = e;
  }
  std::string* error_;
};

}  // namespace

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
  std::string write_error;
  exporter.SetIOHandler(new CheckedIo(&write_error));  // the exporter owns it
  const fs::path out = tmp / path.filename();
  const aiReturn r = exporter.Export(scene, format, out.string());
  const auto named_as_target = [&](std::string e) {  // the temporary folder is not the user's
    for (size_t at; (at = e.find(tmp.string())) != std::string::npos;) e.replace(at, tmp.string().size(), dir.string());
    return e;
  };
  if (!write_error.empty()) input_error(named_as_target(write_error));
  if (r != AI_SUCCESS) throw std::runtime_error("mesh export: assimp failed to write " + path.string() + ": " + exporter.GetErrorString());
  if (textured) {
    std::vector<uchar> png;
    if (!cv::imencode(".png", texture_bgr, png)) throw std::runtime_error("mesh export: could not encode the texture");
    try {
      write_file_atomic(tmp / (stem + ".png"), std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
    } catch (const InputError& e) {
      input_error(named_as_target(e.what()));
    }
  }
  for (const auto& e : fs::directory_iterator(tmp)) fs::rename(e.path(), dir / e.path().filename());
}

}  // namespace tt::export_

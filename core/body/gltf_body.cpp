// Skinned glTF bodies (CesiumMan.glb) through tinygltf: see rigged_body.hpp.
#include <algorithm>
#include <cstring>
#include <functional>
#include <map>

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <tiny_gltf.h>

#include "core/body/rig_tools.hpp"
#include "core/body/rigged_body.hpp"
#include "core/util/error.hpp"

namespace tt::body {

namespace {

struct Images {
  std::map<int, cv::Mat> decoded;
};

bool decode_image(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int,
                  const unsigned char* bytes, int size, void* user) {
  auto* im = static_cast<Images*>(user);
  const cv::Mat buf(1, size, CV_8U, const_cast<unsigned char*>(bytes));
  cv::Mat m = cv::imdecode(buf, cv::IMREAD_COLOR);
  if (m.empty()) {
    if (err) *err += "image " + std::to_string(index) + " could not be decoded; ";
    return true;  // not fatal for the body: it just has no texture
  }
  image->width = m.cols;
  image->height = m.rows;
  image->component = 3;
  im->decoded[index] = m;
  return true;
}

// Reads accessor `a` as doubles, `comps` per element (normalised integers mapped to [0, 1]).
std::vector<double> read_accessor(const tinygltf::Model& model, int a, int comps, const std::string& where) {
  if (a < 0 || a >= static_cast<int>(model.accessors.size())) input_error(where + ": missing accessor");
  const auto& acc = model.accessors[a];
  if (tinygltf::GetNumComponentsInType(static_cast<uint32_t>(acc.type)) != comps)
    input_error(where + ": accessor " + std::to_string(a) + " has " +
                std::to_string(tinygltf::GetNumComponentsInType(static_cast<uint32_t>(acc.type))) + " components, expected " +
                std::to_string(comps));
  if (acc.bufferView < 0) input_error(where + ": sparse or empty accessor " + std::to_string(a) + " not supported");
  const auto& view = model.bufferViews[acc.bufferView];
  const auto& buf = model.buffers[view.buffer];
  const int csize = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(acc.componentType));
  const size_t stride = view.byteStride ? view.byteStride : static_cast<size_t>(csize * comps);
  const size_t base = view.byteOffset + acc.byteOffset;
  if (base + (acc.count ? (acc.count - 1) * stride + static_cast<size_t>(csize * comps) : 0) > buf.data.size())
    input_error(where + ": accessor " + std::to_string(a) + " runs past its buffer");
  std::vector<double> out(acc.count * comps);
  for (size_t i = 0; i < acc.count; ++i)
    for (int c = 0; c < comps; ++c) {
      const unsigned char* p = buf.data.data() + base + i * stride + static_cast<size_t>(c * csize);
      double v = 0;
      switch (acc.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p, 4); v = f; break; }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: v = *p; if (acc.normalized) v /= 255.0; break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t s; std::memcpy(&s, p, 2); v = s; if (acc.normalized) v /= 65535.0; break; }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t u; std::memcpy(&u, p, 4); v = u; break; }
        default: input_error(where + ": accessor " + std::to_string(a) + ": unsupported component type");
      }
      out[i * comps + c] = v;
    }
  return out;
}

Eigen::Matrix4d node_local(const tinygltf::Node& n) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (n.matrix.size() == 16) {
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m(r, c) = n.matrix[c * 4 + r];  // column-major
    return m;
  }
  Eigen::Affine3d a = Eigen::Affine3d::Identity();
  if (n.translation.size() == 3) a.translate(Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]));
  if (n.rotation.size() == 4) a.rotate(Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]));
  if (n.scale.size() == 3) a.scale(Eigen::Vector3d(n.scale[0], n.scale[1], n.scale[2]));
  return a.matrix();
}

}  // namespace

/// Appends one triangle primitive of the skinned mesh to body.model.rest (posed at the default
/// pose by its joints, in the table frame W), its joints and weights to vj / vw and its
/// base-colour texture to body.texture when it has one.
static void read_primitive(const tinygltf::Model& model, const tinygltf::Primitive& prim, const std::string& pw,
                    const std::vector<Eigen::Matrix4d>& joint_mat, const Eigen::Matrix4d& W, const Images& images,
                    RiggedBody& body, std::vector<std::array<int, 4>>& vj, std::vector<std::array<double, 4>>& vw) {
  geometry::Mesh& mesh = body.model.rest;
  const int nj = static_cast<int>(joint_mat.size());
  if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) input_error(pw + ": only triangles are supported");
  auto attr = [&](const char* name) {
    const auto it = prim.attributes.find(name);
    return it == prim.attributes.end() ? -1 : it->second;
  };
  if (attr("POSITION") < 0 || attr("JOINTS_0") < 0 || attr("WEIGHTS_0") < 0)
    input_error(pw + ": needs POSITION, JOINTS_0 and WEIGHTS_0");
  const auto pos = read_accessor(model, attr("POSITION"), 3, pw + " POSITION");
  const auto jo = read_accessor(model, attr("JOINTS_0"), 4, pw + " JOINTS_0");
  const auto we = read_accessor(model, attr("WEIGHTS_0"), 4, pw + " WEIGHTS_0");
  std::vector<double> uv;
  if (attr("TEXCOORD_0") >= 0) uv = read_accessor(model, attr("TEXCOORD_0"), 2, pw + " TEXCOORD_0");
  const int off = static_cast<int>(mesh.vertices.size());
  const size_t n = pos.size() / 3;
  for (size_t k = 0; k < n; ++k) {
    Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
    std::array<int, 4> j4{};
    std::array<double, 4> w4{};
    double sum = 0;
    for (int c = 0; c < 4; ++c) {
      j4[c] = static_cast<int>(jo[k * 4 + c]);
      w4[c] = we[k * 4 + c];
      if (w4[c] > 0 && (j4[c] < 0 || j4[c] >= nj)) input_error(pw + ": vertex " + std::to_string(k) + ": joint index out of range");
      if (w4[c] > 0) A += w4[c] * joint_mat[j4[c]], sum += w4[c];
    }
    if (!(sum > 0)) input_error(pw + ": vertex " + std::to_string(k) + " has no skin weight");
    const Eigen::Vector4d p = W * (A / sum) * Eigen::Vector4d(pos[3 * k], pos[3 * k + 1], pos[3 * k + 2], 1.0);
    mesh.vertices.emplace_back(p.head<3>().cast<float>());
    if (!uv.empty()) mesh.uvs.emplace_back(static_cast<float>(uv[2 * k]), static_cast<float>(uv[2 * k + 1]));
    vj.push_back(j4);
    vw.push_back(w4);
    body.source_vertex.push_back(static_cast<int>(k));
  }
  if (prim.indices >= 0) {
    const auto idx = read_accessor(model, prim.indices, 1, pw + " indices");
    for (size_t i = 0; i + 2 < idx.size(); i += 3)
      mesh.triangles.push_back({off + static_cast<int>(idx[i]), off + static_cast<int>(idx[i + 1]), off + static_cast<int>(idx[i + 2])});
  } else {
    for (size_t i = 0; i + 2 < n; i += 3)
      mesh.triangles.push_back({off + static_cast<int>(i), off + static_cast<int>(i + 1), off + static_cast<int>(i + 2)});
  }
  for (const auto& t : mesh.triangles)
    for (int v : t)
      if (v < 0 || v >= static_cast<int>(mesh.vertices.size())) input_error(pw + ": index out of range");
  // Base-colour texture of the primitive's material.
  if (body.texture.empty() && prim.material >= 0) {
    const int tex = model.materials[prim.material].pbrMetallicRoughness.baseColorTexture.index;
    if (tex >= 0 && model.textures[tex].source >= 0) {
      const auto it = images.decoded.find(model.textures[tex].source);
      if (it != images.decoded.end()) body.texture = it->second;
    }
  }
}

RiggedBody load_gltf_body(const std::filesystem::path& path) {
  const std::string where = path.string();
  tinygltf::TinyGLTF loader;
  Images images;
  loader.SetImageLoader(decode_image, &images);
  tinygltf::Model model;
  std::string err, warn;
  const bool binary = path.extension() == ".glb" || path.extension() == ".GLB";
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path.string())
                         : loader.LoadASCIIFromFile(&model, &err, &warn, path.string());
  if (!ok) input_error(where + ": cannot read glTF (" + err + ")");

  // Global transforms of all nodes (default TRS), parents from the children lists.
  const int nn = static_cast<int>(model.nodes.size());
  std::vector<int> parent(nn, -1);
  for (int i = 0; i < nn; ++i)
    for (int c : model.nodes[i].children) parent[c] = i;
  std::vector<Eigen::Matrix4d> G(nn);
  std::vector<char> done(nn, 0);
  std::function<const Eigen::Matrix4d&(int)> global = [&](int i) -> const Eigen::Matrix4d& {
    if (!done[i]) {
      G[i] = parent[i] < 0 ? node_local(model.nodes[i]) : Eigen::Matrix4d(global(parent[i]) * node_local(model.nodes[i]));
      done[i] = 1;
    }
    return G[i];
  };
  int mesh_node = -1;
  for (int i = 0; i < nn && mesh_node < 0; ++i)
    if (model.nodes[i].mesh >= 0 && model.nodes[i].skin >= 0) mesh_node = i;
  if (mesh_node < 0) input_error(where + ": no skinned mesh (a node with both mesh and skin)");
  const auto& skin = model.skins[model.nodes[mesh_node].skin];
  const int nj = static_cast<int>(skin.joints.size());
  if (nj == 0) input_error(where + ": skin without joints");
  std::vector<Eigen::Matrix4d> ibm(nj, Eigen::Matrix4d::Identity());
  if (skin.inverseBindMatrices >= 0) {
    const auto m = read_accessor(model, skin.inverseBindMatrices, 16, where + ": inverseBindMatrices");
    for (int j = 0; j < nj; ++j)
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) ibm[j](r, c) = m[j * 16 + c * 4 + r];
  }
  std::vector<Eigen::Matrix4d> joint_mat(nj);  // G_j IBM_j: mesh space -> world at the default pose
  for (int j = 0; j < nj; ++j) joint_mat[j] = global(skin.joints[j]) * ibm[j];

  // glTF world (y up, facing +z, metres) -> table frame; feet on z = 0 below.
  Eigen::Matrix4d W = Eigen::Matrix4d::Identity();
  W.topLeftCorner<3, 3>() << 1, 0, 0, 0, 0, -1, 0, 1, 0;

  RiggedBody body;
  geometry::Mesh& mesh = body.model.rest;
  std::vector<std::array<int, 4>> vj;
  std::vector<std::array<double, 4>> vw;
  const auto& gmesh = model.meshes[model.nodes[mesh_node].mesh];
  for (size_t pi = 0; pi < gmesh.primitives.size(); ++pi) {
    read_primitive(model, gmesh.primitives[pi], where + ": primitive " + std::to_string(pi), joint_mat, W, images, body,
                   vj, vw);
  }
  if (!body.texture.empty() && mesh.uvs.size() != mesh.vertices.size()) mesh.uvs.clear();
  float zmin = 1e30f;
  for (const auto& v : mesh.vertices) zmin = std::min(zmin, v.z());
  for (auto& v : mesh.vertices) v.z() -= zmin;
  W(2, 3) = -zmin;
  body.source_to_table = W;
  mesh.normals = geometry::vertex_normals(mesh);

  // The joint hierarchy (parents first) at the default pose, in the table frame.
  std::vector<int> joint_of_node(nn, -1);
  for (int j = 0; j < nj; ++j) joint_of_node[skin.joints[j]] = j;
  std::vector<int> order;  // skin joint indices, parents before children
  std::function<void(int)> visit = [&](int j) {
    order.push_back(j);
    for (int c : model.nodes[skin.joints[j]].children)
      if (joint_of_node[c] >= 0) visit(joint_of_node[c]);
  };
  for (int j = 0; j < nj; ++j) {
    int p = parent[skin.joints[j]];
    while (p >= 0 && joint_of_node[p] < 0) p = parent[p];
    if (p < 0) visit(j);
  }
  if (static_cast<int>(order.size()) != nj) input_error(where + ": skin joints do not form a tree");
  std::vector<int> bone_of_joint(nj);
  for (int i = 0; i < nj; ++i) bone_of_joint[order[i]] = i;
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<Eigen::Vector3d> heads(nj), tails(nj);
  for (int i = 0; i < nj; ++i) {
    const int node = skin.joints[order[i]];
    // glTF does not require unique node names; bones are known by name, so a repeated or missing
    // name gets the joint's index.
    std::string name = model.nodes[node].name;
    if (name.empty() || std::find(names.begin(), names.end(), name) != names.end()) name += "joint" + std::to_string(order[i]);
    names.push_back(name);
    int p = parent[node];
    while (p >= 0 && joint_of_node[p] < 0) p = parent[p];
    parents.push_back(p < 0 ? -1 : bone_of_joint[joint_of_node[p]]);
    heads[i] = (W * global(node).col(3)).head<3>();
  }
  for (int i = 0; i < nj; ++i) {
    std::vector<int> kids;
    for (int c = 0; c < nj; ++c)
      if (parents[c] == i) kids.push_back(c);
    if (!kids.empty()) {
      tails[i] = heads[kids[0]];
    } else if (parents[i] >= 0) {
      tails[i] = heads[i] + 0.5 * (heads[i] - heads[parents[i]]);
    } else {
      tails[i] = heads[i];
    }
  }
  // A skeleton may have several roots in glTF; ours has one: extra roots hang under the first.
  for (int i = 1; i < nj; ++i)
    if (parents[i] < 0) parents[i] = 0;
  body.model.skeleton = skeleton_from_joints(names, parents, heads, tails);

  SkinWeights& w = body.model.weights;
  w.bone.assign(mesh.vertices.size(), {-1, -1, -1, -1});
  w.weight.assign(mesh.vertices.size(), {0, 0, 0, 0});
  for (size_t k = 0; k < vj.size(); ++k) {
    std::vector<std::pair<double, int>> list;
    for (int c = 0; c < 4; ++c)
      if (vw[k][c] > 0) list.push_back({vw[k][c], bone_of_joint[vj[k][c]]});
    set_influences(w, k, list);
  }
  return body;
}

}  // namespace tt::body

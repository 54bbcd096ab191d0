#include "core/geometry/ply_io.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/util/error.hpp"
#include "core/util/file_io.hpp"

namespace tt::geometry {

namespace {

struct Property {
  std::string name;
  std::string type;       // scalar type, or the item type of a list
  std::string count_type;  // non-empty for list properties
};
struct Element {
  std::string name;
  long long count = 0;
  std::vector<Property> props;
};

int type_size(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32")
    return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

double read_binary(const char*& p, const std::string& t) {
  double v = 0;
  if (t == "char" || t == "int8") { int8_t x; std::memcpy(&x, p, 1); v = x; }
  else if (t == "uchar" || t == "uint8") { uint8_t x; std::memcpy(&x, p, 1); v = x; }
  else if (t == "short" || t == "int16") { int16_t x; std::memcpy(&x, p, 2); v = x; }
  else if (t == "ushort" || t == "uint16") { uint16_t x; std::memcpy(&x, p, 2); v = x; }
  else if (t == "int" || t == "int32") { int32_t x; std::memcpy(&x, p, 4); v = x; }
  else if (t == "uint" || t == "uint32") { uint32_t x; std::memcpy(&x, p, 4); v = x; }
  else if (t == "float" || t == "float32") { float x; std::memcpy(&x, p, 4); v = x; }
  else if (t == "double" || t == "float64") { double x; std::memcpy(&x, p, 8); v = x; }
  p += type_size(t);
  return v;
}

/// A list length or vertex index read as a double: InputError unless it fits an int.
int to_int(double v, const std::string& where) {
  if (!(v >= -2147483648.0 && v <= 2147483647.0)) input_error(where + ": list length or index out of range");
  return static_cast<int>(v);
}

/// A colour channel clamped to 0..255 (NaN is 0), as converting a wider value is undefined.
uint8_t to_channel(double v) { return v > 0 ? static_cast<uint8_t>(std::min(v, 255.0)) : 0; }

}  // namespace

Mesh read_ply(const std::filesystem::path& path) {
  const std::string data = tt::read_file(path);
  const std::string where = path.string();
  const size_t end_header = data.find("end_header");
  if (data.rfind("ply", 0) != 0 || end_header == std::string::npos)
    input_error(where + ": not a PLY file");
  size_t body = data.find('\n', end_header);
  if (body == std::string::npos) input_error(where + ": truncated header");
  ++body;
  std::istringstream hs(data.substr(0, end_header));
  std::string line, format;
  std::vector<Element> elements;
  while (std::getline(hs, line)) {
    std::istringstream ls(line);
    std::string kw;
    ls >> kw;
    if (kw == "format") ls >> format;
    else if (kw == "element") {
      Element e;
      ls >> e.name >> e.count;
      elements.push_back(e);
    } else if (kw == "property") {
      if (elements.empty()) input_error(where + ": property before element");
      Property p;
      std::string t;
      ls >> t;
      if (t == "list") ls >> p.count_type >> p.type >> p.name;
      else { p.type = t; ls >> p.name; }
      if (type_size(p.type) == 0 || (!p.count_type.empty() && type_size(p.count_type) == 0))
        input_error(where + ": unknown property type in '" + line + "'");
      elements.back().props.push_back(p);
    }
  }
  const bool ascii = format == "ascii";
  if (!ascii && format != "binary_little_endian")
    input_error(where + ": unsupported PLY format '" + format + "'");

  Mesh mesh;
  const char* p = data.data() + body;
  const char* const pend = data.data() + data.size();
  std::istringstream as(ascii ? data.substr(body) : std::string());
  auto next = [&](const std::string& t) -> double {
    if (ascii) {
      double v;
      if (!(as >> v)) input_error(where + ": truncated ASCII data");
      return v;
    }
    if (p + type_size(t) > pend) input_error(where + ": truncated binary data");
    return read_binary(p, t);
  };
  for (const auto& e : elements) {
    const bool is_vertex = e.name == "vertex";
    const bool is_face = e.name == "face";
    int ix = -1, iy = -1, iz = -1, inx = -1, iny = -1, inz = -1, ir = -1, ig = -1, ib = -1;
    for (int k = 0; k < static_cast<int>(e.props.size()); ++k) {
      const auto& n = e.props[k].name;
      if (n == "x") ix = k; else if (n == "y") iy = k; else if (n == "z") iz = k;
      else if (n == "nx") inx = k; else if (n == "ny") iny = k; else if (n == "nz") inz = k;
      else if (n == "red") ir = k; else if (n == "green") ig = k; else if (n == "blue") ib = k;
    }
    if (is_vertex && (ix < 0 || iy < 0 || iz < 0)) input_error(where + ": vertex lacks x, y, z");
    std::vector<double> vals(e.props.size());
    for (long long i = 0; i < e.count; ++i) {
      std::vector<int> poly;
      for (size_t k = 0; k < e.props.size(); ++k) {
        const auto& pr = e.props[k];
        if (pr.count_type.empty()) {
          vals[k] = next(pr.type);
        } else {
          const int c = to_int(next(pr.count_type), where);
          if (c < 0) input_error(where + ": negative list length");
          for (int j = 0; j < c; ++j) {
            const int idx = to_int(next(pr.type), where);
            if (is_face && (pr.name == "vertex_indices" || pr.name == "vertex_index")) poly.push_back(idx);
          }
        }
      }
      if (is_vertex) {
        mesh.vertices.emplace_back(vals[ix], vals[iy], vals[iz]);
        if (inx >= 0 && iny >= 0 && inz >= 0) mesh.normals.emplace_back(vals[inx], vals[iny], vals[inz]);
        if (ir >= 0 && ig >= 0 && ib >= 0)
          mesh.colors.push_back({to_channel(vals[ir]), to_channel(vals[ig]), to_channel(vals[ib])});
      } else if (is_face) {
        for (size_t j = 2; j < poly.size(); ++j) mesh.triangles.push_back({poly[0], poly[j - 1], poly[j]});
      }
    }
  }
  const int nv = static_cast<int>(mesh.vertices.size());
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || t[k] >= nv) input_error(where + ": face index out of range");
  return mesh;
}

void write_ply(const std::filesystem::path& path, const Mesh& mesh) {
  const bool normals = mesh.normals.size() == mesh.vertices.size() && !mesh.vertices.empty();
  const bool colors = mesh.colors.size() == mesh.vertices.size() && !mesh.vertices.empty();
  std::ostringstream h;
  h << "ply\nformat binary_little_endian 1.0\ncomment Turntable Studio\n";
  h << "element vertex " << mesh.vertices.size() << "\n";
  h << "property float x\nproperty float y\nproperty float z\n";
  if (normals) h << "property float nx\nproperty float ny\nproperty float nz\n";
  if (colors) h << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  h << "element face " << mesh.triangles.size() << "\n";
  h << "property list uchar int vertex_indices\nend_header\n";
  std::string out = h.str();
  auto put = [&](const void* src, size_t n) { out.append(static_cast<const char*>(src), n); };
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    put(mesh.vertices[i].data(), 12);
    if (normals) put(mesh.normals[i].data(), 12);
    if (colors) put(mesh.colors[i].data(), 3);
  }
  for (const auto& t : mesh.triangles) {
    const uint8_t three = 3;
    put(&three, 1);
    put(t.data(), 12);
  }
  tt::write_file_atomic(path, out);
}

}  // namespace tt::geometry

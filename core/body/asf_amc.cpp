#include "core/body/asf_amc.hpp"

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include <Eigen/Geometry>

#include "core/util/error.hpp"

namespace tt::body {

namespace {

constexpr double kInch = 0.0254;

struct Line {
  int number = 0;
  std::vector<std::string> tokens;
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream is(s);
  std::string t;
  while (is >> t) out.push_back(t);
  return out;
}

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

class Reader {
 public:
  Reader(std::istream& in, std::string where) : where_(std::move(where)) {
    std::string s;
    int n = 0;
    while (std::getline(in, s)) {
      ++n;
      if (const auto hash = s.find('#'); hash != std::string::npos) s.resize(hash);
      auto t = split(s);
      if (!t.empty()) lines_.push_back({n, std::move(t)});
    }
  }
  bool done() const { return pos_ >= lines_.size(); }
  const Line& peek() const { return lines_[pos_]; }
  const Line& next() { return lines_[pos_++]; }
  [[noreturn]] void fail(int line, const std::string& what) const {
    input_error(where_ + ":" + std::to_string(line) + ": " + what);
  }
  double number(const Line& l, size_t i) const {
    if (i >= l.tokens.size()) fail(l.number, "expected a number after \"" + l.tokens[0] + "\"");
    return parse_number(l.tokens[i], l.number);
  }
  double parse_number(std::string t, int line) const {
    const std::string lt = lower(t);
    if (lt == "inf" || lt == "+inf") return std::numeric_limits<double>::infinity();
    if (lt == "-inf") return -std::numeric_limits<double>::infinity();
    try {
      size_t used = 0;
      const double v = std::stod(t, &used);
      if (used != t.size()) throw std::invalid_argument(t);
      return v;
    } catch (const std::exception&) {
      fail(line, "malformed number \"" + t + "\"");
    }
  }
  const std::string& where() const { return where_; }

 private:
  std::string where_;
  std::vector<Line> lines_;
  size_t pos_ = 0;
};

bool is_section(const Line& l) { return !l.tokens.empty() && l.tokens[0][0] == ':'; }

Dof dof_from_name(const std::string& name, bool& ok) {
  Dof d;
  const std::string n = lower(name);
  ok = n.size() == 2 && (n[0] == 'r' || n[0] == 't') && n[1] >= 'x' && n[1] <= 'z';
  if (ok) {
    d.type = n[0] == 'r' ? DofType::kRotation : DofType::kTranslation;
    d.axis = n[1] - 'x';
  }
  return d;
}

// Limits: "(lo hi)" pairs, possibly spread over the following lines.
std::vector<std::pair<double, double>> read_limits(Reader& r, const Line& first, size_t count) {
  std::string text;
  for (size_t i = 1; i < first.tokens.size(); ++i) text += first.tokens[i] + " ";
  int last_line = first.number;
  auto pairs_in = [](const std::string& s) {
    size_t n = 0;
    for (char c : s) n += c == '(';
    return n;
  };
  while (pairs_in(text) < count && !r.done() && r.peek().tokens[0][0] == '(') {
    const Line& l = r.next();
    last_line = l.number;
    for (const auto& t : l.tokens) text += t + " ";
  }
  for (auto& c : text)
    if (c == '(' || c == ')') c = ' ';
  const auto nums = split(text);
  if (nums.size() != 2 * count)
    r.fail(last_line, "limits: expected " + std::to_string(count) + " (lo hi) pairs, one per dof, got " +
                          std::to_string(nums.size()) + " numbers");
  std::vector<std::pair<double, double>> out;
  for (size_t i = 0; i < count; ++i)
    out.push_back({r.parse_number(nums[2 * i], last_line), r.parse_number(nums[2 * i + 1], last_line)});
  return out;
}

}  // namespace

Eigen::Matrix3d asf_euler(const Eigen::Vector3d& angles_deg, const std::string& order) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  for (char c : order) {
    const int axis = std::toupper(static_cast<unsigned char>(c)) - 'X';
    if (axis < 0 || axis > 2) continue;
    // The first letter is applied first: it is the rightmost factor.
    m = Eigen::AngleAxisd(angles_deg[axis] * M_PI / 180.0, Eigen::Vector3d::Unit(axis)).toRotationMatrix() * m;
  }
  return m;
}

AsfSkeleton read_asf(const std::string& path) {
  std::ifstream in(path);
  if (!in) input_error(path + ": cannot open ASF file");
  return parse_asf(in, path);
}

namespace {

/// An ASF file's sections as read, in the file's units.
struct AsfFile {
  double length_unit = 1.0;
  bool degrees = true;
  std::vector<AsfBone> file_bones;
  std::map<std::string, std::vector<std::string>> children;
  std::vector<std::vector<std::pair<double, double>>> limits;  // per file bone, in file units
  bool have_hierarchy = false;
  Eigen::Vector3d root_orientation = Eigen::Vector3d::Zero();
  std::string root_axis_order = "XYZ";
  Eigen::Vector3d root_position = Eigen::Vector3d::Zero();
};

/// Reads the sections of an ASF file (out.root_order from :root).
AsfFile read_asf_sections(Reader& r, AsfSkeleton& out) {
  AsfFile a;
  double& length_unit = a.length_unit;
  bool& degrees = a.degrees;
  std::vector<AsfBone>& file_bones = a.file_bones;
  std::map<std::string, std::vector<std::string>>& children = a.children;
  std::vector<std::vector<std::pair<double, double>>>& limits = a.limits;
  bool& have_hierarchy = a.have_hierarchy;
  Eigen::Vector3d& root_orientation = a.root_orientation;
  std::string& root_axis_order = a.root_axis_order;
  Eigen::Vector3d& root_position = a.root_position;
  while (!r.done()) {
    const Line& l = r.next();
    const std::string key = lower(l.tokens[0]);
    if (key == ":version" || key == ":name") continue;
    if (key == ":documentation") {
      while (!r.done() && !is_section(r.peek())) r.next();
    } else if (key == ":units") {
      while (!r.done() && !is_section(r.peek())) {
        const Line& u = r.next();
        const std::string k = lower(u.tokens[0]);
        if (k == "mass") {
          r.number(u, 1);
        } else if (k == "length") {
          length_unit = r.number(u, 1);
          if (!(length_unit > 0)) r.fail(u.number, "units length must be positive");
        } else if (k == "angle") {
          if (u.tokens.size() < 2) r.fail(u.number, "units angle: expected deg or rad");
          const std::string a = lower(u.tokens[1]);
          if (a == "deg" || a == "degree" || a == "degrees") degrees = true;
          else if (a == "rad" || a == "radian" || a == "radians") degrees = false;
          else r.fail(u.number, "units angle: expected deg or rad, got \"" + u.tokens[1] + "\"");
        } else {
          r.fail(u.number, "unknown keyword \"" + u.tokens[0] + "\" in :units");
        }
      }
    } else if (key == ":root") {
      while (!r.done() && !is_section(r.peek())) {
        const Line& u = r.next();
        const std::string k = lower(u.tokens[0]);
        if (k == "order") {
          out.root_order.assign(u.tokens.begin() + 1, u.tokens.end());
          for (const auto& t : out.root_order) {
            bool ok = false;
            dof_from_name(t, ok);
            if (!ok) r.fail(u.number, "root order: unknown dof name \"" + t + "\"");
          }
        } else if (k == "axis") {
          if (u.tokens.size() < 2) r.fail(u.number, "root axis: expected an order like XYZ");
          root_axis_order = u.tokens[1];
        } else if (k == "position") {
          root_position = Eigen::Vector3d(r.number(u, 1), r.number(u, 2), r.number(u, 3));
        } else if (k == "orientation") {
          root_orientation = Eigen::Vector3d(r.number(u, 1), r.number(u, 2), r.number(u, 3));
        } else {
          r.fail(u.number, "unknown keyword \"" + u.tokens[0] + "\" in :root");
        }
      }
    } else if (key == ":bonedata") {
      while (!r.done() && !is_section(r.peek())) {
        const Line& b = r.next();
        if (lower(b.tokens[0]) != "begin") r.fail(b.number, "expected \"begin\" of a bone, got \"" + b.tokens[0] + "\"");
        AsfBone bone;
        bone.line = b.number;
        std::vector<std::pair<double, double>> lim;
        bool ended = false;
        while (!r.done() && !ended) {
          const Line& u = r.next();
          const std::string k = lower(u.tokens[0]);
          if (k == "end") {
            ended = true;
          } else if (k == "id" || k == "bodymass" || k == "cofmass") {
            r.number(u, 1);
          } else if (k == "name") {
            if (u.tokens.size() < 2) r.fail(u.number, "name: expected a bone name");
            bone.name = u.tokens[1];
          } else if (k == "direction") {
            bone.direction = Eigen::Vector3d(r.number(u, 1), r.number(u, 2), r.number(u, 3));
          } else if (k == "length") {
            bone.length_m = r.number(u, 1);
          } else if (k == "axis") {
            bone.axis_deg = Eigen::Vector3d(r.number(u, 1), r.number(u, 2), r.number(u, 3));
            if (u.tokens.size() >= 5) bone.axis_order = u.tokens[4];
          } else if (k == "dof") {
            for (size_t i = 1; i < u.tokens.size(); ++i) {
              bool ok = false;
              dof_from_name(u.tokens[i], ok);
              if (!ok)
                r.fail(u.number, "bone " + (bone.name.empty() ? std::string("?") : bone.name) + ": unknown dof name \"" +
                                     u.tokens[i] + "\" (expected rx ry rz tx ty tz)");
              bone.dofs.push_back(lower(u.tokens[i]));
            }
          } else if (k == "limits") {
            lim = read_limits(r, u, bone.dofs.size());
          } else {
            r.fail(u.number, "unknown keyword \"" + u.tokens[0] + "\" in bone " +
                                 (bone.name.empty() ? std::string("data") : bone.name));
          }
        }
        if (!ended) r.fail(b.number, "bone " + bone.name + ": missing \"end\"");
        if (bone.name.empty()) r.fail(b.number, "bone without a name");
        if (lim.empty()) lim.assign(bone.dofs.size(), {-std::numeric_limits<double>::infinity(),
                                                       std::numeric_limits<double>::infinity()});
        for (const auto& fb : file_bones)
          if (fb.name == bone.name) r.fail(b.number, "bone " + bone.name + " defined twice");
        if (bone.name == "root") r.fail(b.number, "a bone may not be called root");
        const double n = bone.direction.norm();
        if (n > 0) bone.direction /= n;
        file_bones.push_back(bone);
        limits.push_back(lim);
      }
    } else if (key == ":hierarchy") {
      have_hierarchy = true;
      if (r.done() || lower(r.peek().tokens[0]) != "begin") r.fail(l.number, ":hierarchy: expected \"begin\"");
      r.next();
      bool ended = false;
      while (!r.done()) {
        const Line& u = r.next();
        if (lower(u.tokens[0]) == "end") {
          ended = true;
          break;
        }
        const std::string& parent = u.tokens[0];
        bool known = parent == "root";
        for (const auto& fb : file_bones) known = known || fb.name == parent;
        if (!known) r.fail(u.number, "hierarchy: unknown bone \"" + parent + "\"");
        for (size_t i = 1; i < u.tokens.size(); ++i) {
          bool k2 = false;
          for (const auto& fb : file_bones) k2 = k2 || fb.name == u.tokens[i];
          if (!k2) r.fail(u.number, "hierarchy: unknown bone \"" + u.tokens[i] + "\"");
          children[parent].push_back(u.tokens[i]);
        }
      }
      if (!ended) r.fail(l.number, ":hierarchy: missing \"end\"");
    } else {
      r.fail(l.number, "unknown keyword \"" + l.tokens[0] + "\"");
    }
  }
  return a;
}

/// Our skeleton from an ASF file's bones and hierarchy (parents before children, T_b and R_b,
/// limits, the AMC channel map).
void build_asf_skeleton(Reader& r, AsfFile& a, const std::string& where, AsfSkeleton& out) {
  double& length_unit = a.length_unit;
  bool& degrees = a.degrees;
  std::vector<AsfBone>& file_bones = a.file_bones;
  std::map<std::string, std::vector<std::string>>& children = a.children;
  std::vector<std::vector<std::pair<double, double>>>& limits = a.limits;
  Eigen::Vector3d& root_orientation = a.root_orientation;
  std::string& root_axis_order = a.root_axis_order;
  Eigen::Vector3d& root_position = a.root_position;
  // Units.
  out.metres_per_unit = kInch / length_unit;
  out.file_angles_in_degrees = degrees;
  const double to_deg = degrees ? 1.0 : 180.0 / M_PI;
  out.root_position = root_position * out.metres_per_unit;
  out.root_axis = asf_euler(root_orientation * to_deg, root_axis_order);

  // Bone order: depth-first from the root in hierarchy order (parents before children).
  std::map<std::string, int> file_index;
  for (size_t i = 0; i < file_bones.size(); ++i) file_index[file_bones[i].name] = static_cast<int>(i);
  std::vector<std::pair<std::string, int>> order;  // (name, parent index in `order`)
  std::function<void(const std::string&, int)> visit = [&](const std::string& name, int parent) {
    const int me = static_cast<int>(order.size());
    for (const auto& o : order)
      if (o.first == name) input_error(where + ": hierarchy: bone " + name + " has two parents or a cycle");
    order.push_back({name, parent});
    for (const auto& c : children[name]) visit(c, me);
  };
  visit("root", -1);
  if (order.size() != file_bones.size() + 1)
    for (const auto& fb : file_bones) {
      bool found = false;
      for (const auto& o : order) found = found || o.first == fb.name;
      if (!found) r.fail(fb.line, "bone " + fb.name + " is not in the :hierarchy");
    }

  // Our skeleton (see header for the derivation of T_b and R_b).
  AsfBone root;
  root.name = "root";
  for (const auto& t : out.root_order) root.dofs.push_back(lower(t));
  std::vector<Eigen::Matrix3d> C(order.size());
  for (size_t i = 0; i < order.size(); ++i) {
    Bone b;
    b.name = order[i].first;
    b.parent = order[i].second;
    out.amc_to_theta.emplace_back();
    if (i == 0) {
      C[0] = out.root_axis;
      b.rest_offset.topLeftCorner<3, 3>() = C[0];
      b.rest_offset.topRightCorner<3, 1>() = out.root_position;
      // Translations first (acting in the root's axes), then the rotations in reverse file order.
      std::vector<int> tr, rot;
      for (size_t k = 0; k < root.dofs.size(); ++k) (root.dofs[k][0] == 't' ? tr : rot).push_back(static_cast<int>(k));
      std::vector<int> ours(tr.begin(), tr.end());
      ours.insert(ours.end(), rot.rbegin(), rot.rend());
      out.amc_to_theta[0].assign(root.dofs.size(), 0);
      for (size_t k = 0; k < ours.size(); ++k) {
        bool ok = false;
        b.dofs.push_back(dof_from_name(root.dofs[ours[k]], ok));
        out.amc_to_theta[0][ours[k]] = static_cast<int>(k);
      }
      out.asf_bones.push_back(root);
    } else {
      const int fi = file_index.at(b.name);
      AsfBone ab = file_bones[fi];
      ab.length_m *= out.metres_per_unit;
      ab.axis_deg *= to_deg;
      C[i] = asf_euler(ab.axis_deg, ab.axis_order);
      const AsfBone& pb = out.asf_bones[b.parent];
      const Eigen::Matrix3d Cp_inv = C[b.parent].transpose();
      b.rest_offset.topLeftCorner<3, 3>() = Cp_inv * C[i];
      b.rest_offset.topRightCorner<3, 1>() = Cp_inv * (pb.direction * pb.length_m);
      b.tip = C[i].transpose() * (ab.direction * ab.length_m);
      const size_t n = ab.dofs.size();
      out.amc_to_theta[i].assign(n, 0);
      for (size_t k = 0; k < n; ++k) {
        const size_t file_k = n - 1 - k;  // R_b = R_dofN ... R_dof1
        bool ok = false;
        Dof d = dof_from_name(ab.dofs[file_k], ok);
        const double s = d.type == DofType::kRotation ? to_deg : out.metres_per_unit;
        d.lo = limits[fi][file_k].first * s;
        d.hi = limits[fi][file_k].second * s;
        if (d.lo > d.hi) r.fail(ab.line, "bone " + ab.name + ": limit lo > hi for " + ab.dofs[file_k]);
        b.dofs.push_back(d);
        out.amc_to_theta[i][file_k] = static_cast<int>(k);
      }
      out.asf_bones.push_back(ab);
    }
    out.skeleton.bones.push_back(b);
  }
  // θ offsets.
  for (size_t i = 0; i < order.size(); ++i)
    for (auto& k : out.amc_to_theta[i]) k += out.skeleton.dof_offset(static_cast<int>(i));
  out.skeleton.validate(where);
}

}  // namespace

AsfSkeleton parse_asf(std::istream& in, const std::string& where) {
  Reader r(in, where);
  AsfSkeleton out;
  out.source = where;
  AsfFile a = read_asf_sections(r, out);
  const bool have_hierarchy = a.have_hierarchy;
  if (!have_hierarchy) input_error(where + ": no :hierarchy section");
  if (out.root_order.empty()) out.root_order = {"TX", "TY", "TZ", "RX", "RY", "RZ"};

  build_asf_skeleton(r, a, where, out);
  return out;
}

AmcMotion read_amc(const std::string& path, const AsfSkeleton& asf, int max_frames) {
  std::ifstream in(path);
  if (!in) input_error(path + ": cannot open AMC file");
  return parse_amc(in, path, asf, max_frames);
}

AmcMotion parse_amc(std::istream& in, const std::string& where, const AsfSkeleton& asf, int max_frames) {
  AmcMotion m;
  const Skeleton& s = asf.skeleton;
  bool degrees = asf.file_angles_in_degrees;
  std::map<std::string, int> index;
  for (int i = 0; i < s.bone_count(); ++i) index[s.bones[i].name] = i;
  std::string line;
  int n = 0;
  Eigen::VectorXd theta;
  std::vector<char> seen;
  int frame_line = 0;
  auto finish = [&] {
    if (m.frame_numbers.size() > m.frames.size()) {
      for (int i = 0; i < s.bone_count(); ++i)
        if (!seen[i] && !s.bones[i].dofs.empty())
          input_error(where + ":" + std::to_string(frame_line) + ": frame " + std::to_string(m.frame_numbers.back()) +
                      " lacks bone " + s.bones[i].name);
      m.frames.push_back(theta);
    }
  };
  auto fail = [&](const std::string& what) { input_error(where + ":" + std::to_string(n) + ": " + what); };
  while (std::getline(in, line)) {
    ++n;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    const auto t = split(line);
    if (t.empty()) continue;
    if (t[0][0] == ':') {
      const std::string k = lower(t[0]);
      if (k == ":degrees") degrees = true;
      else if (k == ":radians") degrees = false;
      else if (k != ":fully-specified") fail("unknown keyword \"" + t[0] + "\"");
      continue;
    }
    if (t.size() == 1 && std::isdigit(static_cast<unsigned char>(t[0][0]))) {
      finish();
      if (max_frames >= 0 && static_cast<int>(m.frames.size()) >= max_frames) return m;
      try {
        m.frame_numbers.push_back(std::stoi(t[0]));
      } catch (const std::exception&) {
        fail("malformed frame number \"" + t[0] + "\"");
      }
      theta = s.zero_pose();
      seen.assign(s.bones.size(), 0);
      frame_line = n;
      continue;
    }
    if (m.frame_numbers.size() == m.frames.size()) fail("bone line before the first frame number");
    const auto it = index.find(t[0]);
    if (it == index.end()) fail("frame " + std::to_string(m.frame_numbers.back()) + ": unknown bone \"" + t[0] + "\"");
    const int b = it->second;
    const auto& map = asf.amc_to_theta[b];
    const size_t have = t.size() - 1;
    if (have != map.size())
      fail("frame " + std::to_string(m.frame_numbers.back()) + ", bone " + t[0] + ": expected " +
           std::to_string(map.size()) + " values, got " + std::to_string(have));
    if (seen[b]) fail("frame " + std::to_string(m.frame_numbers.back()) + ": bone " + t[0] + " given twice");
    seen[b] = 1;
    Eigen::Vector3d translation = Eigen::Vector3d::Zero();
    bool has_translation = false;
    for (size_t i = 0; i < have; ++i) {
      double v = 0;
      try {
        size_t used = 0;
        v = std::stod(t[i + 1], &used);
        if (used != t[i + 1].size()) throw std::invalid_argument(t[i + 1]);
      } catch (const std::exception&) {
        fail("frame " + std::to_string(m.frame_numbers.back()) + ", bone " + t[0] + ": malformed value \"" + t[i + 1] +
             "\"");
      }
      const Dof& d = s.bones[b].dofs[map[i] - s.dof_offset(b)];
      if (d.type == DofType::kRotation) {
        theta[map[i]] = degrees ? v : v * 180.0 / M_PI;
      } else {
        theta[map[i]] = v * asf.metres_per_unit;
        if (b == 0) {
          translation[d.axis] = v * asf.metres_per_unit;
          has_translation = true;
        }
      }
    }
    if (b == 0 && has_translation) {
      // The root's translation is global; our translation dofs act in the root's axes C_root.
      const Eigen::Vector3d local = asf.root_axis.transpose() * translation;
      for (size_t i = 0; i < have; ++i) {
        const Dof& d = s.bones[0].dofs[map[i]];
        if (d.type == DofType::kTranslation) theta[map[i]] = local[d.axis];
      }
    }
  }
  finish();
  return m;
}

Eigen::Matrix4d cmu_to_table() {
  Eigen::Matrix4d w = Eigen::Matrix4d::Identity();
  w.topLeftCorner<3, 3>() << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  return w;
}

Skeleton cmu_skeleton_in_table_frame(const Skeleton& cmu) {
  Skeleton s = cmu;
  s.bones[0].rest_offset = cmu_to_table() * s.bones[0].rest_offset;
  return s;
}

}  // namespace tt::body

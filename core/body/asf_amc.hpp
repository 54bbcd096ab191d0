#pragma once
// Acclaim ASF/AMC (the CMU motion capture database's format) mapped onto our Skeleton.
//
// CMU's convention (ASF 1.10, column vectors): every bone b has an axis frame C_b (Euler angles
// "axis ax ay az XYZ" in the rest/global frame, C_b = Rz Ry Rx for order XYZ), a rest direction
// d_b and a length l_b. Its global rotation in a pose is
//   G_b = G_parent C_b Rm_b C_b^{-1},   Rm_b = R_dofN ... R_dof2 R_dof1  (dof order "rx ry rz"
//   means x is applied first, i.e. Rm = Rz Ry Rx), and the bone runs from its parent's end to
//   its own end = start + G_b d_b l_b.
// We give bone b the frame M_b = [G_b C_b, start_b], which makes Eq. 1 exact with
//   T_b = [C_p^{-1} C_b, C_p^{-1} d_p l_p]   and   R_b = Rm_b (dofs listed in reverse file order),
// tip_b = C_b^{-1} d_b l_b. The root's AMC translation is global: M_root = T(position + t) C_root Rm.
// Lengths are converted to metres: a file value x is x / `length` inches (:units length),
// 1 inch = 0.0254 m. Angles are kept in degrees (converted when the file says rad).
// The skeleton is in CMU's frame (y up, subject facing +z, its left +x) unless converted with
// cmu_to_table().
#include <iosfwd>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/body/skeleton.hpp"

namespace tt::body {

/// One bone as the ASF file states it (converted to metres and degrees).
struct AsfBone {
  std::string name;
  int line = 0;                                   // line of its "begin" in the file
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // unit, global rest frame
  double length_m = 0.0;
  Eigen::Vector3d axis_deg = Eigen::Vector3d::Zero();
  std::string axis_order = "XYZ";
  std::vector<std::string> dofs;                  // as in the file ("rx", "ry", ...); AMC value order
};

struct AsfSkeleton {
  std::string source;               // file name, for messages
  double metres_per_unit = 0.0;     // 0.0254 / :units length
  bool file_angles_in_degrees = true;
  std::vector<AsfBone> asf_bones;   // in our bone order (index = Skeleton bone index); [0] is root
  std::vector<std::string> root_order;  // "TX" ... "RZ" as in ":root order"
  Eigen::Matrix3d root_axis = Eigen::Matrix3d::Identity();  // C_root (":root orientation")
  Eigen::Vector3d root_position = Eigen::Vector3d::Zero();  // metres
  Skeleton skeleton;                // CMU frame, metres, degrees; zero pose = ASF rest pose
  /// For bone b and the i-th AMC value of that bone: index into θ (translations of the root
  /// need root_axis applied, see amc_values_to_theta).
  std::vector<std::vector<int>> amc_to_theta;
};

/// Rotation matrix of ASF Euler angles (degrees) applied in `order` (e.g. "XYZ": x first).
Eigen::Matrix3d asf_euler(const Eigen::Vector3d& angles_deg, const std::string& order);

/// Parses an ASF file; InputError naming the file and line for unknown keywords, unknown dof
/// names, malformed numbers, unknown bones in the hierarchy.
AsfSkeleton read_asf(const std::string& path);
AsfSkeleton parse_asf(std::istream& in, const std::string& where);

/// One AMC motion: θ per frame for the ASF's skeleton (CMU frame).
struct AmcMotion {
  std::vector<int> frame_numbers;
  std::vector<Eigen::VectorXd> frames;
  size_t size() const { return frames.size(); }
};

/// Reads AMC frames (all when max_frames < 0). InputError naming file, line, frame and bone for
/// an unknown bone, a line with too few or too many values, a bone missing from a frame.
AmcMotion read_amc(const std::string& path, const AsfSkeleton& asf, int max_frames = -1);
AmcMotion parse_amc(std::istream& in, const std::string& where, const AsfSkeleton& asf, int max_frames = -1);

/// The rigid change of frame from CMU's (y up, facing +z) to the table frame (z up, facing -y,
/// subject's left +x): (x, y, z) -> (x, -z, y).
Eigen::Matrix4d cmu_to_table();

/// The same skeleton with the table frame applied in front of the root (M'_b = W M_b);
/// the root's freedoms keep acting in CMU axes.
Skeleton cmu_skeleton_in_table_frame(const Skeleton& cmu);

}  // namespace tt::body

#include "core/refine/bone_pieces.hpp"

#include <algorithm>

#include "core/util/error.hpp"

namespace tt::refine {

namespace {
void add_views(hull::Piece& piece, const capture::Capture& cap, const silhouette::SilhouetteSet& sils,
               const std::vector<Eigen::Matrix4d>& table_from_piece_per_frame) {
  for (int c : sils.cameras)
    for (size_t ti = 0; ti < sils.frames.size(); ++ti) {
      const int t = sils.frames[ti];
      hull::View v;
      v.silhouette = sils.at(c, t);
      v.camera = cap.cameras[static_cast<size_t>(c)];
      v.camera_from_piece = cap.camera_from_table(c, t) * table_from_piece_per_frame[ti];  // Eq. 7
      piece.views.push_back(std::move(v));
    }
}
}  // namespace

std::vector<hull::Piece> bone_pieces(const body::SkinnedModel& model, const std::vector<Eigen::VectorXd>& poses,
                                     const capture::Capture& cap, const silhouette::SilhouetteSet& sils,
                                     const RefineOptions& opt) {
  const body::Skeleton& s = model.skeleton;
  if (poses.size() != cap.frames.size())
    throw std::invalid_argument("bone_pieces: one pose per capture frame expected");
  const auto rest = body::forward_kinematics(s, s.zero_pose());  // M̂_b
  std::vector<std::vector<Eigen::Matrix4d>> M(poses.size());     // M_b(θ_t)
  for (size_t t = 0; t < poses.size(); ++t) M[t] = body::forward_kinematics(s, poses[t]);

  std::vector<geometry::Box3> boxes(static_cast<size_t>(s.bone_count()));
  std::vector<int> counts(static_cast<size_t>(s.bone_count()), 0);
  std::vector<Eigen::Matrix4d> rest_inv(rest.size());
  for (size_t b = 0; b < rest.size(); ++b) rest_inv[b] = rest[b].inverse();
  for (size_t k = 0; k < model.rest.vertices.size(); ++k)
    for (int i = 0; i < body::kMaxInfluences; ++i) {
      const int b = model.weights.bone[k][i];
      if (b < 0 || model.weights.weight[k][i] < opt.tau) continue;
      const Eigen::Vector4d v(model.rest.vertices[k].x(), model.rest.vertices[k].y(), model.rest.vertices[k].z(), 1.0);
      boxes[static_cast<size_t>(b)].extend((rest_inv[static_cast<size_t>(b)] * v).head<3>().cast<float>());
      ++counts[static_cast<size_t>(b)];
    }

  std::vector<hull::Piece> pieces;
  for (int b = 0; b < s.bone_count(); ++b) {
    if (counts[static_cast<size_t>(b)] < opt.min_vertices) continue;
    hull::Piece p;
    p.name = s.bones[static_cast<size_t>(b)].name;
    p.box = boxes[static_cast<size_t>(b)];
    if (opt.segment_radius_m > 0) {
      const bool leaf = s.children(b).empty();
      const Eigen::Vector3f tip = (s.bones[static_cast<size_t>(b)].tip * (leaf ? opt.leaf_extension : 1.0)).cast<float>();
      const Eigen::Vector3f r = Eigen::Vector3f::Constant(static_cast<float>(opt.segment_radius_m));
      for (const Eigen::Vector3f& q : {Eigen::Vector3f(Eigen::Vector3f::Zero()), tip}) {
        p.box.extend(q - r);
        p.box.extend(q + r);
      }
    }
    const Eigen::Vector3f m = Eigen::Vector3f::Constant(static_cast<float>(opt.box_margin_m));
    p.box.lo -= m;
    p.box.hi += m;
    p.table0_from_piece = M[0][static_cast<size_t>(b)];
    std::vector<Eigen::Matrix4d> per_frame;
    for (int t : sils.frames) per_frame.push_back(M[static_cast<size_t>(t)][static_cast<size_t>(b)]);
    add_views(p, cap, sils, per_frame);
    p.outlier_views = std::min(opt.outlier_views, static_cast<int>(p.views.size()) - 1);
    pieces.push_back(std::move(p));
  }
  if (pieces.empty()) input_error("refine: no bone has vertices of weight >= tau");
  return pieces;
}

}  // namespace tt::refine

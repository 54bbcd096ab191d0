#include "core/calib/table_angles.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "core/util/error.hpp"

namespace tt::calib {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The board's rotation (board to camera), or nullopt without a board.
std::optional<Eigen::Matrix3d> board_rotation(const cv::Mat& image, const capture::Camera& cam, const BoardSpec& board) {
  const auto v = detect_board(image, board);
  if (!v) return std::nullopt;
  cv::Mat K, dist, rvec, tvec, R;
  cv::eigen2cv(cam.K, K);
  if (!cam.distortion.empty()) dist = cv::Mat(cam.distortion, true).reshape(1, 1);
  cv::solvePnP(v->object, v->image, K, dist, rvec, tvec);
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d out;
  cv::cv2eigen(R, out);
  return out;
}

std::string fmt_deg(double d) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", d);
  return b;
}

// a - b wrapped into [-180, 180).
double wrapped(double a, double b) { return std::remainder(a - b, 360.0); }

}  // namespace

std::vector<double> table_angle_curve(capture::ImageStream& stream, const capture::Camera& camera, const BoardSpec& board,
                                      int first, const JobContext& ctx) {
  const Eigen::Matrix3d world_from_camera = camera.world_to_camera.topLeftCorner<3, 3>().transpose();
  std::vector<double> curve;
  int axis = -1;  // the board axis whose heading gives the angle, chosen at the first sighting
  double last = kNaN;
  const int n = stream.frame_count();
  for (int k = std::max(first, 0); k < n; ++k) {
    ctx.check_stop();
    const auto R = board_rotation(stream.frame(k), camera, board);
    if (!R) {
      curve.push_back(kNaN);
      continue;
    }
    const Eigen::Matrix3d W = world_from_camera * *R;  // the board's axes in the world
    // x unless the board stands with x within 45 degrees of upright (then y): every camera makes
    // the same choice for the same board, a tie between two flat axes never arises.
    if (axis < 0) axis = std::abs(W(2, 0)) < std::sqrt(0.5) ? 0 : 1;
    double a = std::atan2(W(1, axis), W(0, axis)) * 180.0 / M_PI;
    if (!std::isnan(last)) a = last + wrapped(a, last);
    curve.push_back(last = a);
    if ((k - first) % 10 == 0)
      ctx.report(static_cast<double>(k - first + 1) / (n - first), "import",
                 "frame " + std::to_string(k) + ": table at " + fmt_deg(a) + " deg");
  }
  return curve;
}

TableAngleSelection select_by_table_angle(const std::vector<double>& curve, const std::string& stream,
                                          const TableAngleOptions& opt) {
  if (!(opt.every_deg > 0) || opt.every_deg > 180) input_error(stream + ": --every-deg must be in (0, 180]");
  const int wanted = opt.count > 0 ? opt.count : static_cast<int>(std::ceil(360.0 / opt.every_deg - 1e-9));
  TableAngleSelection out;
  int ref = -1, prev = -1, dir = 0, next = 1;  // ref, prev: curve indices; dir: the turn's sense
  const auto turn = [&](int i) { return curve[static_cast<size_t>(i)] - curve[static_cast<size_t>(ref)]; };
  const auto keep = [&](int i) {
    out.frames.push_back(opt.first + i);
    out.angles_deg.push_back(turn(i));
  };
  for (int i = 0; i < static_cast<int>(curve.size()) && static_cast<int>(out.frames.size()) < wanted; ++i) {
    if (std::isnan(curve[static_cast<size_t>(i)])) {
      ++out.without_board;
      continue;
    }
    if (ref < 0) {
      ref = prev = i;
      keep(i);
      continue;
    }
    const double a = turn(i), step = std::abs(a - turn(prev));
    if (step > opt.every_deg)
      input_error(stream + ": the table turns " + fmt_deg(step) + " deg between frames " + std::to_string(opt.first + prev) +
                  " and " + std::to_string(opt.first + i) + ", more than --every-deg " + fmt_deg(opt.every_deg) +
                  " (or the board's pose flipped there)");
    if (dir == 0 && std::abs(a) >= 0.5 * opt.every_deg) dir = a > 0 ? 1 : -1;
    if (dir != 0 && dir * a >= next * opt.every_deg) {
      // The sighting nearer to the step: this one, or the last one before it.
      const double target = next * opt.every_deg;
      const bool prev_nearer = opt.first + prev != out.frames.back() && target - dir * turn(prev) < dir * a - target;
      keep(prev_nearer ? prev : i);
      ++next;
    }
    prev = i;
  }
  if (ref < 0) input_error(stream + ": no frame from " + std::to_string(opt.first) + " on shows the board");
  if (static_cast<int>(out.frames.size()) < wanted)
    input_error(stream + ": the table turns " + fmt_deg(std::abs(turn(prev))) + " deg from frame " +
                std::to_string(out.frames.front()) + " to " + std::to_string(opt.first + prev) + ", " +
                std::to_string(out.frames.size()) + " of " + std::to_string(wanted) + " steps of " + fmt_deg(opt.every_deg) +
                " deg");
  return out;
}

StreamSync sync_by_table_angle(const std::vector<double>& first, const std::vector<double>& other, int max_shift,
                               const std::string& stream) {
  const auto seen = [](const std::vector<double>& c) {
    return static_cast<int>(std::count_if(c.begin(), c.end(), [](double v) { return !std::isnan(v); }));
  };
  const int need = std::max(5, std::min(seen(first), seen(other)) / 4);
  // Median |angle difference| over the frames both show at each offset.
  std::vector<std::pair<double, int>> by_offset;  // (residual, offset)
  std::vector<int> compared;
  for (int off = -max_shift; off <= max_shift; ++off) {
    std::vector<double> d;
    for (int k = std::max(0, -off); k < static_cast<int>(first.size()) && k + off < static_cast<int>(other.size()); ++k) {
      const double a = first[static_cast<size_t>(k)], b = other[static_cast<size_t>(k + off)];
      if (!std::isnan(a) && !std::isnan(b)) d.push_back(std::abs(wrapped(b, a)));
    }
    if (static_cast<int>(d.size()) < need) continue;
    std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
    by_offset.push_back({d[d.size() / 2], off});
    compared.push_back(static_cast<int>(d.size()));
  }
  if (by_offset.empty())
    input_error(stream + ": too few frames show the board in both this stream and the first camera's to synchronise them (" +
                std::to_string(seen(other)) + " and " + std::to_string(seen(first)) + ")");
  const size_t best = static_cast<size_t>(std::min_element(by_offset.begin(), by_offset.end()) - by_offset.begin());
  const auto [r1, off1] = by_offset[best];
  double r2 = std::numeric_limits<double>::infinity();  // the best match two or more frames away
  for (const auto& [r, off] : by_offset)
    if (std::abs(off - off1) >= 2) r2 = std::min(r2, r);
  if (r1 > 1.0)
    input_error(stream + ": no offset matches the first camera's table angles (best " + fmt_deg(r1) + " deg off, at offset " +
                std::to_string(off1) + ")");
  if (r2 < std::max(3 * r1, r1 + 0.3))
    input_error(stream + ": the table angles match at more than one offset (" + std::to_string(off1) + ": " + fmt_deg(r1) +
                " deg; another: " + fmt_deg(r2) + " deg): does the table turn while both cameras see the board?");
  return {off1, r1, compared[best]};
}

namespace {

// The table's angle along each stream that a rig camera filmed, read once per camera.
class AngleCurves {
 public:
  AngleCurves(const capture::Capture& rig, const BoardSpec& board, const JobContext& ctx) : rig_(rig), board_(board), ctx_(ctx) {}
  const std::vector<double>& of(const capture::StreamSource& s) {
    auto it = curves_.find(s.camera);
    if (it != curves_.end()) return it->second;
    const int c = rig_.camera_index(s.camera);
    if (c < 0) input_error("import: the rig has no camera " + s.camera);
    capture::ImageStream stream(s.path);
    return curves_[s.camera] = table_angle_curve(stream, rig_.cameras[static_cast<size_t>(c)], board_, 0, ctx_);
  }

 private:
  const capture::Capture& rig_;
  const BoardSpec& board_;
  const JobContext& ctx_;
  std::map<std::string, std::vector<double>> curves_;
};

capture::StreamSource& source_of(capture::StreamImportOptions& opt, const std::string& camera, const char* option) {
  for (auto& s : opt.sources)
    if (s.camera == camera) return s;
  input_error(std::string("import: ") + option + " " + camera + ": no stream for that camera");
}

void sync_streams(const capture::Capture& rig, capture::StreamImportOptions& opt, AngleCurves& curves,
                  std::vector<std::string>& notes) {
  const capture::StreamSource& ref = source_of(opt, rig.cameras.at(0).name, "--sync-by-table");
  const std::vector<double> first = curves.of(ref);
  for (auto& s : opt.sources) {
    if (s.camera == ref.camera) continue;
    const auto& other = curves.of(s);
    const int shift = static_cast<int>(std::max(first.size(), other.size())) - 1;
    const StreamSync sync = sync_by_table_angle(first, other, shift, s.path.string());
    s.offset = sync.offset;
    char line[200];
    std::snprintf(line, sizeof line, "%s: offset %d from the table angles (%d frames compared, median %.2f deg apart)",
                  s.camera.c_str(), sync.offset, sync.frames_compared, sync.residual_deg);
    notes.push_back(line);
  }
}

void select_by_angle(const capture::Capture& rig, const TableAngleImport& t, capture::StreamImportOptions& opt,
                     AngleCurves& curves, std::vector<std::string>& notes) {
  if (opt.step_deg != 0) input_error("import: --every-deg measures the table's angles; --step-deg would replace them");
  if (opt.selection.every > 0 || opt.selection.every_s > 0) input_error("import: --every-deg, --every and --every-s exclude each other");
  const std::string name = t.angle_camera.empty() ? rig.cameras.at(0).name : t.angle_camera;
  const capture::StreamSource& src = source_of(opt, name, "--angle-camera");
  const std::vector<double>& curve = curves.of(src);
  TableAngleOptions to;
  to.every_deg = t.every_deg;
  to.first = std::clamp(opt.selection.first + src.offset, 0, static_cast<int>(curve.size()));
  to.count = opt.selection.count;
  const auto sel = select_by_table_angle(std::vector<double>(curve.begin() + to.first, curve.end()), src.path.string(), to);
  opt.selection.frames.clear();
  for (int k : sel.frames) opt.selection.frames.push_back(k - src.offset);  // the first camera's index
  opt.angles_deg = sel.angles_deg;
  char line[200];
  std::snprintf(line, sizeof line, "%s: %zu frames by table angle, every %.1f deg to %.2f deg (%d frames without the board)",
                name.c_str(), sel.frames.size(), t.every_deg, sel.angles_deg.back(), sel.without_board);
  notes.push_back(line);
}

}  // namespace

std::vector<std::string> apply_table_angles(const capture::Capture& rig, const BoardSpec& board, const TableAngleImport& t,
                                            capture::StreamImportOptions& opt, const JobContext& ctx) {
  std::vector<std::string> notes;
  if (!t.sync && t.every_deg == 0) return notes;
  if (rig.cameras.empty()) input_error("import: the rig has no camera");
  AngleCurves curves(rig, board, ctx);
  if (t.sync) sync_streams(rig, opt, curves, notes);
  if (t.every_deg != 0) select_by_angle(rig, t, opt, curves, notes);
  return notes;
}

}  // namespace tt::calib

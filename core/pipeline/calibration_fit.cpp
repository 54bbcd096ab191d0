#include "core/pipeline/calibration_fit.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <limits>

#include <Eigen/Geometry>

#include "core/pipeline/outline_gap.hpp"
#include "core/util/error.hpp"
#include "core/util/file_io.hpp"

namespace tt::pipeline {

using nlohmann::json;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
/// The search meshes the hull this coarse: the gap is an outline's, which the hull field's
/// sub-voxel interpolation keeps to a fraction of a pixel.
constexpr double kSearchVoxelM = 0.01;
/// Probe half-widths of the sweeps (degrees): the first reaches the largest expected error, the
/// last resolves about a third of a pixel at the rigs' focal lengths.
constexpr double kProbeDeg[] = {0.2, 0.08, 0.03};

Eigen::Matrix4d rotated(const Eigen::Matrix4d& world_to_camera, const Eigen::Vector3d& deg) {
  const double angle = deg.norm() * kDeg;
  if (angle <= 0) return world_to_camera;
  Eigen::Matrix4d d = Eigen::Matrix4d::Identity();
  d.topLeftCorner<3, 3>() = Eigen::AngleAxisd(angle, deg.normalized()).toRotationMatrix();
  return d * world_to_camera;  // about the camera's centre, in its own frame
}

capture::Capture rotated_cameras(const capture::Capture& cap, const std::vector<int>& cams,
                                 const std::vector<Eigen::Vector3d>& deg) {
  capture::Capture out = cap;
  for (size_t k = 0; k < cams.size(); ++k) {
    auto& cam = out.cameras[static_cast<size_t>(cams[k])];
    cam.world_to_camera = rotated(cam.world_to_camera, deg[k]);
  }
  return out;
}

/// The search: the legs' mean gap of the coarse hull for given rotations (x: 3 per camera).
struct Objective {
  const capture::Capture& cap;
  const silhouette::SilhouetteSet& sils;
  const Outlines& outlines;
  hull::Options coarse;
  const JobContext& ctx;
  int evaluations = 0;
  int most = 1;  // the search's evaluations at most, for progress

  double operator()(const Eigen::VectorXd& x) {
    ++evaluations;
    ctx.check_stop();
    ctx.report(std::min(1.0, static_cast<double>(evaluations) / most), "calibration", "refining the cameras' rotations");
    const JobContext quiet{ctx.stop, {}};  // the hulls' own progress would restart at every evaluation
    std::vector<Eigen::Vector3d> deg(sils.cameras.size());
    for (size_t k = 0; k < deg.size(); ++k) deg[k] = x.segment<3>(static_cast<Eigen::Index>(3 * k));
    const capture::Capture c = rotated_cameras(cap, sils.cameras, deg);
    try {
      const geometry::Mesh h = hull::extract({hull::capture_piece(c, sils)}, coarse, quiet);
      return outlines.gap(c, h).legs_mean;
    } catch (const InputError&) {
      return std::numeric_limits<double>::infinity();  // rotated so far the cones no longer meet
    }
  }
};

/// One coordinate's move: probes at +-h, then the minimum of the parabola through the three.
void coordinate_step(Objective& f, Eigen::VectorXd& x, double& best, Eigen::Index p, double h) {
  Eigen::VectorXd lo = x, hi = x;
  lo[p] -= h;
  hi[p] += h;
  const double fl = std::abs(lo[p]) <= kMaxCorrectionDeg ? f(lo) : std::numeric_limits<double>::infinity();
  const double fh = std::abs(hi[p]) <= kMaxCorrectionDeg ? f(hi) : std::numeric_limits<double>::infinity();
  Eigen::VectorXd arg = x;
  double val = best;
  if (fl < val) val = fl, arg = lo;
  if (fh < val) val = fh, arg = hi;
  const double curve = fl - 2 * best + fh;
  if (std::isfinite(curve) && curve > 1e-9) {
    const double d = std::clamp(h * (fl - fh) / (2 * curve), -h, h);
    if (std::abs(d) > 0.2 * h && std::abs(d) < 0.8 * h) {  // not a probe again
      Eigen::VectorXd at = x;
      at[p] += d;
      if (const double fd = f(at); fd < val) val = fd, arg = at;
    }
  }
  x = arg;
  best = val;
}

}  // namespace

json CalibrationFit::to_json() const {
  json cams = json::array();
  for (size_t k = 0; k < cameras.size(); ++k) {
    const Eigen::Vector3d& r = rotation_deg[k];
    cams.push_back({{"camera", cameras[k]}, {"rotation_deg", {r.x(), r.y(), r.z()}}});
  }
  return {{"searched", searched}, {"applied", applied}, {"cameras", cams}, {"gap_before_px", gap_before_px},
          {"gap_after_px", gap_after_px}, {"evaluations", evaluations}, {"seconds", seconds}};
}

CalibrationFit CalibrationFit::from_json(const json& j) {
  CalibrationFit f;
  f.searched = j.at("searched").get<bool>();
  f.applied = j.at("applied").get<bool>();
  for (const auto& c : j.at("cameras")) {
    f.cameras.push_back(c.at("camera").get<std::string>());
    const auto r = c.at("rotation_deg").get<std::vector<double>>();
    if (r.size() != 3 || !std::all_of(r.begin(), r.end(), [](double v) { return std::isfinite(v); }))
      input_error("calibration: rotation_deg must be three finite numbers");
    f.rotation_deg.emplace_back(r[0], r[1], r[2]);
  }
  f.gap_before_px = j.value("gap_before_px", 0.0);
  f.gap_after_px = j.value("gap_after_px", 0.0);
  f.evaluations = j.value("evaluations", 0);
  f.seconds = j.value("seconds", 0.0);
  return f;
}

CalibrationFit fit_calibration(const capture::Capture& cap, const silhouette::SilhouetteSet& sils,
                               const hull::Options& hopt, const JobContext& ctx) {
  const auto t0 = std::chrono::steady_clock::now();
  CalibrationFit fit;
  for (int c : sils.cameras) fit.cameras.push_back(cap.cameras[static_cast<size_t>(c)].name);
  fit.rotation_deg.assign(sils.cameras.size(), Eigen::Vector3d::Zero());
  hull::Options coarse = hopt;
  coarse.voxel_m = std::max(hopt.voxel_m, kSearchVoxelM);
  // One working volume for every evaluation, a little wider than the given calibration's.
  if (!coarse.box.valid()) coarse.box = hull::working_volume(hull::capture_piece(cap, sils), ctx, 0.05);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(3 * sils.cameras.size()));
  const int sweeps = static_cast<int>(std::size(kProbeDeg));
  const Outlines outlines(sils);
  Objective f{cap, sils, outlines, coarse, ctx, 0, 1 + 3 * sweeps * static_cast<int>(x.size())};
  double best = f(x);
  fit.gap_before_px = fit.gap_after_px = best;
  if (best > kCoherentGapPx && std::isfinite(best) && sils.cameras.size() <= kMaxSearchedCameras) {
    fit.searched = true;
    for (double h : kProbeDeg)
      for (Eigen::Index p = 0; p < x.size(); ++p) coordinate_step(f, x, best, p, h);
    fit.gap_after_px = best;
    fit.applied = fit.gap_before_px - best >= kMinGainPx;
    if (fit.applied)
      for (size_t k = 0; k < sils.cameras.size(); ++k) fit.rotation_deg[k] = x.segment<3>(static_cast<Eigen::Index>(3 * k));
  }
  fit.evaluations = f.evaluations;
  fit.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return fit;
}

capture::Capture with_calibration(const capture::Capture& cap, const CalibrationFit& fit) {
  if (!fit.applied) return cap;
  std::vector<int> cams;
  for (const auto& name : fit.cameras) {
    const int c = cap.camera_index(name);
    if (c < 0) input_error("calibration: no camera named \"" + name + "\" in the capture");
    cams.push_back(c);
  }
  return rotated_cameras(cap, cams, fit.rotation_deg);
}

capture::Capture project_capture(const Project& p) {
  const capture::Capture cap = capture::read_capture(p.capture);
  const fs::path file = p.path("calibration.json");
  if (!fs::exists(file)) return cap;
  // A damaged record leaves the cameras as calibrated; the next reconstruction writes it again.
  try {
    return with_calibration(cap, CalibrationFit::from_json(read_json(file)));
  } catch (const InputError&) {
  } catch (const nlohmann::json::exception&) {
  }
  return cap;
}

}  // namespace tt::pipeline

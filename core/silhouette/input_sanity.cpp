#include "core/silhouette/input_sanity.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include <Eigen/Geometry>

#include "core/util/error.hpp"
#include "core/util/parallel.hpp"

namespace tt::silhouette {

namespace {

const char* const kSide[4] = {"top", "bottom", "left", "right"};

std::string camera_label(const capture::Camera& cam) {
  return "camera " + cam.name + (cam.is_holdout() ? " (holdout)" : "");
}

/// "camera L, frames 0-7 (every frame)" or "camera L, frame 3".
std::string where(const capture::Capture& cap, int c, const std::vector<int>& frames) {
  std::string s = camera_label(cap.cameras[static_cast<size_t>(c)]) + (frames.size() == 1 ? ", frame " : ", frames ");
  s += frame_list(frames);
  if (frames.size() > 1 && frames.size() == cap.frames.size()) s += " (every frame)";
  return s;
}

/// "L, R": the cameras' names.
std::string names(const capture::Capture& cap, const std::vector<int>& cameras) {
  std::string s;
  for (int c : cameras) s += (s.empty() ? "" : ", ") + cap.cameras[static_cast<size_t>(c)].name;
  return s;
}

/// The frames of camera slot ci whose look satisfies pred.
template <class Pred>
std::vector<int> frames_where(const std::vector<MaskLook>& looks, size_t ci, size_t T, Pred pred) {
  std::vector<int> out;
  for (size_t t = 0; t < T; ++t)
    if (pred(looks[ci * T + t])) out.push_back(static_cast<int>(t));
  return out;
}

/// Every camera's mask of every frame, looked at in parallel (index camera slot * T + frame).
std::vector<MaskLook> look_at_all(const capture::Capture& cap, const std::vector<int>& cameras,
                                  const std::function<cv::Mat(int, int)>& mask_of) {
  const size_t T = cap.frames.size();
  std::vector<MaskLook> looks(cameras.size() * T);
  tt::parallel_for(0, looks.size(), [&](size_t i) {
    const int c = cameras[i / T], t = static_cast<int>(i % T);
    const cv::Mat m = mask_of(c, t);
    const capture::Camera& cam = cap.cameras[static_cast<size_t>(c)];
    if (m.cols != cam.width || m.rows != cam.height)
      input_error(where(cap, c, {t}) + ": the mask is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                  ", the camera " + std::to_string(cam.width) + "x" + std::to_string(cam.height));
    looks[i] = look_at_mask(m);
  });
  return looks;
}

/// Warnings for the edges a camera's silhouettes touch.
void border_warnings(const capture::Capture& cap, int c, const std::vector<MaskLook>& looks, size_t ci,
                     std::vector<std::string>& out) {
  const size_t T = cap.frames.size();
  for (int side = 0; side < 4; ++side) {
    const auto f = frames_where(looks, ci, T, [&](const MaskLook& l) {
      return l.coverage < kFullCoverage && l.border_px[side] >= kBorderMinPx;
    });
    if (!f.empty())
      out.push_back(where(cap, c, f) + ": the silhouette touches the " + kSide[side] +
                    " image border: the subject is cut off there and the model loses what lies beyond it");
  }
}

}  // namespace

std::string frame_list(const std::vector<int>& frames) {
  std::ostringstream s;
  for (size_t i = 0; i < frames.size();) {
    size_t j = i;
    while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
    s << (i ? ", " : "") << frames[i];
    if (j > i) s << "-" << frames[j];
    i = j + 1;
  }
  return s.str();
}

MaskLook look_at_mask(const cv::Mat& mask) {
  MaskLook l;
  if (mask.empty()) return l;
  const cv::Mat in = mask >= 128;
  l.coverage = static_cast<double>(cv::countNonZero(in)) / static_cast<double>(in.total());
  l.border_px[0] = cv::countNonZero(in.row(0));
  l.border_px[1] = cv::countNonZero(in.row(in.rows - 1));
  l.border_px[2] = cv::countNonZero(in.col(0));
  l.border_px[3] = cv::countNonZero(in.col(in.cols - 1));
  return l;
}

InputFindings check_input(const capture::Capture& cap, const std::vector<int>& cameras,
                          const std::function<cv::Mat(int, int)>& mask_of) {
  InputFindings r;
  const size_t T = cap.frames.size();
  const std::vector<MaskLook> looks = look_at_all(cap, cameras, mask_of);
  const auto full = [](const MaskLook& l) { return l.coverage > kFullCoverage; };
  const auto empty = [](const MaskLook& l) { return l.coverage < kEmptyCoverage; };
  std::vector<std::string> empty_errors;
  for (size_t ci = 0; ci < cameras.size(); ++ci) {
    const int c = cameras[ci];
    const capture::Camera& cam = cap.cameras[static_cast<size_t>(c)];
    if (const auto f = frames_where(looks, ci, T, full); !f.empty()) {
      std::string w = where(cap, c, f) + ": the silhouette covers nearly the whole image (a failed segmentation?)";
      if (!cam.is_holdout()) {
        w += "; camera " + cam.name + " is left out of the reconstruction";
        r.excluded.push_back(c);
      }
      r.warnings.push_back(w);
    }
    const bool excluded = !r.excluded.empty() && r.excluded.back() == c;
    if (const auto f = frames_where(looks, ci, T, empty); !f.empty() && !excluded) {
      if (!cam.is_holdout())
        empty_errors.push_back(where(cap, c, f) + ": the silhouette is empty, so the camera sees nothing of the subject "
                               "there, and an empty silhouette carves the whole model away");
      else
        r.warnings.push_back(where(cap, c, f) + ": the silhouette is empty; the held-out Jaccard of these frames means nothing");
    }
    if (!excluded) border_warnings(cap, c, looks, ci, r.warnings);
  }
  if (!empty_errors.empty()) input_error(empty_errors.front());
  const auto recon = cap.reconstruct_cameras();
  if (!recon.empty() && std::all_of(recon.begin(), recon.end(), [&](int c) {
        return std::find(r.excluded.begin(), r.excluded.end(), c) != r.excluded.end();
      }))
    input_error("cameras " + names(cap, recon) + ": every reconstruct camera has silhouettes that cover nearly the "
                "whole image (a failed segmentation?); nothing is left to reconstruct from");
  for (auto& w : check_geometry(cap)) r.warnings.push_back(std::move(w));
  return r;
}

namespace {

/// A warning when no point of the table's axis (0 to 2 m above the table at frame 0) projects
/// into the camera's image.
void axis_in_view(const capture::Capture& cap, int c, std::vector<std::string>& out) {
  const capture::Camera& cam = cap.cameras[static_cast<size_t>(c)];
  const capture::Projector P(cam, cap.camera_from_table(c, 0));
  for (int k = 0; k <= 20; ++k) {
    Eigen::Vector2d uv;
    if (P.project(Eigen::Vector3d(0, 0, 0.1 * k), uv) && uv.x() >= 0 && uv.y() >= 0 && uv.x() < cam.width &&
        uv.y() < cam.height)
      return;
  }
  out.push_back(camera_label(cam) + ": the turntable's axis (0 to 2 m above the table) is nowhere in its image, so "
                "it can hardly see the subject (check its world_to_camera)");
}

/// Frames t >= 1 whose table pose moved the table's centre or tilted its axis against frame 0's.
void fixed_axis(const capture::Capture& cap, std::vector<std::string>& out) {
  const Eigen::Matrix4d& M0 = cap.frames[0].table_to_world;
  std::vector<int> moved, tilted;
  for (size_t t = 1; t < cap.frames.size(); ++t) {
    const Eigen::Matrix4d& M = cap.frames[t].table_to_world;
    if ((M.topRightCorner<3, 1>() - M0.topRightCorner<3, 1>()).norm() > 0.01) moved.push_back(static_cast<int>(t));
    const double cosang = M.block<3, 1>(0, 2).dot(M0.block<3, 1>(0, 2));
    if (cosang < std::cos(2.0 * M_PI / 180.0)) tilted.push_back(static_cast<int>(t));
  }
  if (!moved.empty())
    out.push_back("turntable, frames " + frame_list(moved) + ": the table's centre moves more than 10 mm from frame 0's; "
                  "the poses do not turn about one fixed axis");
  if (!tilted.empty())
    out.push_back("turntable, frames " + frame_list(tilted) + ": the table's axis tilts more than 2 deg from frame 0's; "
                  "the poses do not turn about one fixed axis");
}

/// Steps of no turn, of the other direction, or far from the mean step.
void steady_steps(const capture::Capture& cap, std::vector<std::string>& out) {
  const capture::TurntableMotion m = capture::estimate_turntable_motion(cap);
  if (!m.valid) return;
  std::vector<int> still, back, uneven;
  for (size_t i = 0; i < m.steps_deg.size(); ++i) {
    const double s = m.steps_deg[i];
    const int t = static_cast<int>(i) + 1;
    if (std::abs(s) < 0.05) still.push_back(t);
    else if (s * m.step_deg < 0) back.push_back(t);
    else if (std::abs(s - m.step_deg) > 0.5 * std::abs(m.step_deg)) uneven.push_back(t);
  }
  if (!still.empty())
    out.push_back("turntable, frames " + frame_list(still) + ": the table has the previous frame's pose (no turn)");
  if (!back.empty())
    out.push_back("turntable, frames " + frame_list(back) + ": the table turns back against the other frames' direction");
  if (!uneven.empty())
    out.push_back("turntable, frames " + frame_list(uneven) + ": the step differs from the mean step (" +
                  std::to_string(static_cast<int>(std::lround(m.step_deg))) + " deg) by more than half; frames missing or out of order?");
}

}  // namespace

namespace {

/// InputError naming the file when an existing image's size is not its camera's.
void check_image_sizes(const capture::Capture& cap) {
  const size_t T = cap.frames.size();
  tt::parallel_for(0, cap.cameras.size() * T, [&](size_t i) {
    const int c = static_cast<int>(i / T), t = static_cast<int>(i % T);
    const capture::Camera& cam = cap.cameras[static_cast<size_t>(c)];
    if (!std::filesystem::exists(cap.image_path(c, t))) return;
    const cv::Size s = cap.image_size(c, t);
    if (s.width != cam.width || s.height != cam.height)
      input_error(cap.image_path(c, t).string() + ": image is " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                  ", camera " + cam.name + " is " + std::to_string(cam.width) + "x" + std::to_string(cam.height));
  });
}

/// The set without the given cameras.
void drop_cameras(SilhouetteSet& sils, const std::vector<int>& drop) {
  SilhouetteSet kept;
  kept.frames = sils.frames;
  const size_t F = sils.frames.size();
  for (size_t ci = 0; ci < sils.cameras.size(); ++ci) {
    if (std::find(drop.begin(), drop.end(), sils.cameras[ci]) != drop.end()) continue;
    kept.cameras.push_back(sils.cameras[ci]);
    kept.sources.push_back(sils.sources[ci]);
    kept.items.insert(kept.items.end(), sils.items.begin() + static_cast<long>(ci * F),
                      sils.items.begin() + static_cast<long>((ci + 1) * F));
  }
  sils = std::move(kept);
}

}  // namespace

InputFindings check_silhouette_set(const capture::Capture& cap, SilhouetteSet& sils) {
  check_image_sizes(cap);
  std::vector<int> cameras = sils.cameras;
  for (int h : cap.holdout_cameras())
    if (cap.has_masks(h)) cameras.push_back(h);
  const auto in_set = [&](int c) { return std::find(sils.cameras.begin(), sils.cameras.end(), c) != sils.cameras.end(); };
  InputFindings r = check_input(cap, cameras, [&](int c, int t) {
    return in_set(c) && sils.frames.size() == cap.frames.size() ? sils.at(c, t)->mask() : cap.load_mask(c, t);
  });
  drop_cameras(sils, r.excluded);
  return r;
}

std::vector<std::string> check_geometry(const capture::Capture& cap) {
  std::vector<std::string> out;
  if (cap.frames.empty()) return out;
  for (size_t c = 0; c < cap.cameras.size(); ++c) axis_in_view(cap, static_cast<int>(c), out);
  fixed_axis(cap, out);
  steady_steps(cap, out);
  return out;
}

}  // namespace tt::silhouette

#pragma once
// How consistent the silhouettes are with each other: how far each view's outline reaches
// beyond the projection of the hull carved by all the others. Clean masks of a still subject
// and an exact calibration put the hull's outline on every silhouette's (gap ~0); noisy mask
// boundaries and calibration errors erode the hull inside each view's outline, by about the
// noise. A moving subject's arms and trunk give large gaps too, so the figure is the mean over
// the legs' outline, which stand still on the turntable.
#include <nlohmann/json.hpp>

#include "core/capture/capture.hpp"
#include "core/geometry/mesh.hpp"
#include "core/silhouette/capture_silhouettes.hpp"

namespace tt::pipeline {

/// The lowest share of a silhouette's rows, where the legs stand still while arms and trunk move.
inline constexpr double kLegsShare = 0.25;
/// Gaps beyond this (a leg that did move, a cut-off foot) count as this much.
inline constexpr float kGapClipPx = 8.0f;

struct OutlineGap {
  double legs_mean = 0;       // pixels: the mean gap over the legs' outline pixels of every view
  long long legs_samples = 0;
  double all_median = 0;      // pixels: the median gap over every outline pixel
  std::vector<long long> hist;  // every outline pixel's gap in quarter pixels (the last bin: 10 px and more)
  nlohmann::json to_json() const;
};

/// Outline gaps of clean masks: the legs' outlines reach up to this far beyond the plain SFS hull
/// from pixel quantisation and small motion alone (0.17-0.40 px over the suite's bodies, poses
/// and rigs; noisy masks 1.5-3.3 px; docs/accuracy.md).
inline constexpr double kCleanGapPx = 0.5;

/// The refinements tolerate the measured noise up to this much: beyond it the gap is mostly the
/// cameras' calibration error, which a wider tolerance only blurs (docs/accuracy.md).
inline constexpr double kMaxNoiseTolerancePx = 1.0;
/// Above this the masks disagree enough for a warning.
inline constexpr double kNoisyMasksPx = 2.0;

/// The masks' noise in pixels from an OutlineGap's JSON: the legs' mean gap less what clean
/// masks show (0 for an empty record, as projects made before it was measured have).
double mask_noise_px(const nlohmann::json& outline_gap);

/// Distance (pixels) from every outline pixel of every silhouette of `sils` to the mesh's
/// rendered silhouette in that view (0 where the mesh covers it); the mesh in the table frame.
OutlineGap outline_gap(const capture::Capture& cap, const silhouette::SilhouetteSet& sils, const geometry::Mesh& hull);

/// The outline pixels of every view of a silhouette set, found once, for measuring many hulls
/// against them (the calibration search): gap(cap, hull) equals outline_gap(cap, sils, hull).
class Outlines {
 public:
  explicit Outlines(const silhouette::SilhouetteSet& sils);
  OutlineGap gap(const capture::Capture& cap, const geometry::Mesh& hull) const;

 private:
  struct View {
    cv::Rect box;                  // the silhouette's bounding box
    std::vector<cv::Point> pixels;  // its outline, row by row
    size_t legs_from = 0;          // pixels[legs_from..] are in the lowest kLegsShare of its rows
  };
  const silhouette::SilhouetteSet& sils_;
  std::vector<View> views_;  // as sils.items
};

}  // namespace tt::pipeline

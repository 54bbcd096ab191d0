#pragma once
// Foreground segmentation of turntable images: difference to a clean plate (background/<cam>.png)
// or a colour key learned from the image border (blue or green table and backdrop), then
// morphological clean-up, removal of strips along the image border, the subject's connected
// parts and hole filling. What is dropped is reported.
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace tt::silhouette {

struct SegmentOptions {
  int open_px = 1;                      // radius of the opening that removes specks (0 = none)
  int close_px = 2;                     // radius of the closing that bridges cracks (0 = none)
  double min_component_fraction = 0.05; // keep components with area >= this x the largest's
  double max_hole_fraction = 0.01;      // fill enclosed background holes smaller than this x the
                                        // foreground area (0 = none, < 0 = every hole)
  double diff_threshold = 0;            // background difference threshold (Lab units; 0 = automatic:
                                        // 4 x the median difference, clamped to [5, 25])
  double diff_luma_weight = 0.8;        // weight of lightness in the difference (< 1 tolerates shadows)
  double key_tolerance = 1.0;           // scales the key's hue tolerance
  double strip_max_depth_fraction = 0.05;  // border strips are at most this x the smaller image
                                           // side deep (0 = keep border strips)
  double strip_min_extent_fraction = 0.2;  // ... and at least this x the border's length long
  double max_component_gap_fraction = 0.05;  // other components are kept only this close (x the
                                             // smaller image side) to the subject (< 0 = anywhere)
};

/// A region segmentation dropped from the foreground, and why.
struct DroppedRegion {
  enum class Reason { kBorderStrip, kSeparateComponent };
  Reason reason = Reason::kSeparateComponent;
  std::string side;  // border strips: "bottom", "left", "top" or "right"
  int pixels = 0;
  cv::Rect box;      // bounding box in the image
};
const char* to_string(DroppedRegion::Reason r);  // "border strip", "small/separate component"

/// A cleaned mask and what the clean-up dropped from it.
struct SegmentResult {
  cv::Mat mask;  // CV_8UC1 0/255
  std::vector<DroppedRegion> dropped;
};

/// A colour key (HSV; hue in degrees 0..360, saturation and value 0..1).
struct KeyColor {
  double hue_deg = 0;
  double hue_tol_deg = 20;
  double min_sat = 0.2;
  double min_val = 0.05;
  double border_fraction = 0;  // share of the border band that matched the key when learned
  std::string name() const;    // "blue", "green", ... by hue
};

/// Learns a key colour from a band along the image border. nullopt when the border is not
/// dominated by one saturated colour (then there is no key to segment with).
std::optional<KeyColor> learn_key_color(const cv::Mat& bgr);

/// Raw foreground (CV_8UC1 0/255) of pixels that do not match the key.
cv::Mat key_foreground(const cv::Mat& bgr, const KeyColor& key, const SegmentOptions& opt = {});

/// Raw foreground of pixels that differ from the clean plate (CIE Lab distance with the
/// lightness down-weighted; threshold given or noise-adaptive).
cv::Mat difference_foreground(const cv::Mat& bgr, const cv::Mat& background, const SegmentOptions& opt = {});

/// Keeps components (8-connected) with area >= min_fraction x the largest one's.
cv::Mat keep_largest_components(const cv::Mat& mask, double min_fraction);
/// The subject's parts: the largest component and, transitively, the components of at least
/// min_fraction x its area within max_gap_px of what is kept (max_gap_px < 0: anywhere). Appends
/// the others to `dropped`.
cv::Mat keep_subject_components(const cv::Mat& mask, double min_fraction, double max_gap_px,
                                std::vector<DroppedRegion>* dropped = nullptr);
/// Removes strips along the image border: foreground runs from a border at most max_depth_px
/// deep over at least min_extent_fraction of that border's length, cut through where the
/// subject meets them. Appends one region per side with a strip to `dropped`.
cv::Mat remove_border_strips(const cv::Mat& mask, int max_depth_px, double min_extent_fraction,
                             std::vector<DroppedRegion>* dropped = nullptr);
/// Fills enclosed background regions (not touching the image border) of at most max_area_px
/// pixels (< 0: all).
cv::Mat fill_holes(const cv::Mat& mask, double max_area_px);
/// Opening, closing, border strips, the subject's components and hole filling as set in the
/// options.
cv::Mat clean_mask(const cv::Mat& raw, const SegmentOptions& opt = {});
/// clean_mask with what it dropped.
SegmentResult clean_mask_report(const cv::Mat& raw, const SegmentOptions& opt = {});

/// Full segmentation of one image: with the clean plate when given (non-empty), else with the key.
cv::Mat segment_image(const cv::Mat& bgr, const cv::Mat& background, const std::optional<KeyColor>& key,
                      const SegmentOptions& opt = {});
/// segment_image with what the clean-up dropped.
SegmentResult segment_image_report(const cv::Mat& bgr, const cv::Mat& background, const std::optional<KeyColor>& key,
                                   const SegmentOptions& opt = {});

}  // namespace tt::silhouette

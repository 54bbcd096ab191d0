#pragma once
// Foreground segmentation of turntable images: difference to a clean plate (background/<cam>.png)
// or a colour key learned from the image border (blue or green table and backdrop), then
// morphological clean-up, the largest connected components and hole filling.
#include <optional>
#include <string>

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
/// Fills enclosed background regions (not touching the image border) of at most max_area_px
/// pixels (< 0: all).
cv::Mat fill_holes(const cv::Mat& mask, double max_area_px);
/// Opening, closing, largest components and hole filling as set in the options.
cv::Mat clean_mask(const cv::Mat& raw, const SegmentOptions& opt = {});

/// Full segmentation of one image: with the clean plate when given (non-empty), else with the key.
cv::Mat segment_image(const cv::Mat& bgr, const cv::Mat& background, const std::optional<KeyColor>& key,
                      const SegmentOptions& opt = {});

}  // namespace tt::silhouette

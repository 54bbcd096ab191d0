#pragma once
// Silhouettes of a whole capture: masks read from masks/ where the capture has them, computed
// otherwise (clean plate difference, else a colour key learned from the image border), and the
// `segment` stage that writes masks/.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/capture/capture.hpp"
#include "core/silhouette/segmentation.hpp"
#include "core/silhouette/silhouette.hpp"
#include "core/util/job.hpp"

namespace tt::silhouette {

enum class MaskSource { kMasks, kBackground, kKey };
const char* to_string(MaskSource s);

/// How camera c's silhouettes are obtained. With prefer_masks, existing masks/ win. Otherwise the
/// clean plate background/<camera>.png, else a key colour learned from the border of the
/// camera's first frame (`key` is set then). Throws InputError naming the camera when there are
/// neither masks, nor a background, nor a key colour.
MaskSource choose_source(const capture::Capture& cap, int c, bool prefer_masks, std::optional<KeyColor>* key);

/// The silhouettes of a set of cameras and frames (capture indices), grown by grow_px.
class SilhouetteSet {
 public:
  std::vector<int> cameras, frames;
  std::vector<MaskSource> sources;  // per entry of cameras
  /// Silhouette of capture camera c at capture frame t (must be in the set).
  const std::shared_ptr<const Silhouette>& at(int c, int t) const;
  std::vector<std::shared_ptr<const Silhouette>> items;  // [camera slot * frames.size() + frame slot]
};

/// Loads (or computes) the masks and their distance fields in parallel. Progress phase
/// "silhouettes"; checks the stop token.
SilhouetteSet load_silhouettes(const capture::Capture& cap, const std::vector<int>& cameras,
                               const std::vector<int>& frames, float grow_px, const SegmentOptions& opt,
                               const JobContext& ctx);

struct SegmentReport {
  struct Camera {
    std::string name;
    MaskSource source = MaskSource::kKey;
    std::string key;      // key colour name when keyed
    int written = 0;      // masks written
    bool skipped = false; // already had masks and overwrite was off
    double mean_area_fraction = 0;  // mean share of the image covered by the subject
    struct Frame {
      int frame = 0;
      std::vector<DroppedRegion> dropped;
    };
    std::vector<Frame> dropped;  // the frames where segmentation dropped regions, in order
  };
  std::vector<Camera> cameras;
  int written = 0;
};

/// `turntable segment`: computes masks for the cameras (all when empty) and writes masks/
/// atomically. Cameras that already have every mask are skipped unless overwrite. Progress
/// phase "segment". InputError (naming the camera) when a camera has no background and no key.
SegmentReport segment_capture(const capture::Capture& cap, const std::vector<int>& cameras, bool overwrite,
                              const SegmentOptions& opt, const JobContext& ctx);

/// Camera c's silhouette at frame t as the pipeline sees it: masks/ when the camera has every
/// mask, else segmented (clean plate or key colour).
cv::Mat camera_mask(const capture::Capture& cap, int c, int t, const SegmentOptions& opt = {});

/// Writes the segmentation of every frame of camera c that has no mask file yet (atomically), so
/// that masks/ holds the whole camera before one mask is edited; returns how many were written.
int fill_missing_masks(const capture::Capture& cap, int c, const SegmentOptions& opt, const JobContext& ctx);

/// One line summarising what segmentation dropped in a camera's frames, by reason, e.g. "12 border
/// strip (bottom) in frames 0000-0011, 9600 px per frame; 1 small/separate component in frame
/// 0003, 840 px per frame"; empty when nothing was dropped.
std::string dropped_summary(const std::vector<SegmentReport::Camera::Frame>& frames);

}  // namespace tt::silhouette

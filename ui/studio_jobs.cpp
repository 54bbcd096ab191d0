#include "ui/studio_jobs.hpp"

#include "core/util/error.hpp"

namespace tt::ui {

namespace {

// Reads every image and mask of the capture (capture::Capture loaders: existence, decoding,
// sizes), one file at a time so that a stop is honoured within one decode.
void check_capture(const JobContext& ctx, const JobInputs& in, JobOutputs&) {
  if (!in.capture) input_error("no capture is open");
  const auto& cap = *in.capture;
  const int nc = static_cast<int>(cap.cameras.size()), nt = static_cast<int>(cap.frames.size());
  const int total = std::max(1, nc * nt);
  for (int c = 0; c < nc; ++c) {
    const bool masks = cap.has_masks(c);
    for (int t = 0; t < nt; ++t) {
      ctx.check_stop();
      const cv::Mat img = cap.load_image(c, t);
      if (img.cols != cap.cameras[c].width || img.rows != cap.cameras[c].height)
        input_error(cap.image_path(c, t).string() + ": size differs from camera " + cap.cameras[c].name);
      if (masks) {
        const cv::Mat m = cap.load_mask(c, t);
        if (m.size() != img.size()) input_error(cap.mask_path(c, t).string() + ": mask size differs from its image");
      }
      const int done = c * nt + t + 1;
      ctx.report(static_cast<double>(done) / total, "check",
                 "camera " + cap.cameras[c].name + " frame " + std::to_string(t));
    }
  }
}

std::vector<StepDef> make_steps() {
  std::vector<StepDef> s;
  s.push_back({"check", "Check capture images", "", check_capture, false});
  const char* pending = "not available in this build yet (core stage pending)";
  for (auto [name, label, skel] :
       {std::tuple{"segment", "Segment silhouettes", false}, std::tuple{"hull", "Initial hull", false},
        std::tuple{"fit", "Fit skeleton (automatic guess)", false}, std::tuple{"skin", "Skin", true},
        std::tuple{"track", "Track", true}, std::tuple{"refine", "Refine", true},
        std::tuple{"loop", "Full loop", true}, std::tuple{"texture", "Texture", true},
        std::tuple{"export", "Export", true}})
    s.push_back({name, label, pending, nullptr, skel});
  return s;
}

}  // namespace

const std::vector<StepDef>& studio_steps() {
  static const std::vector<StepDef> s = make_steps();
  return s;
}

const StepDef* find_step(const std::string& name) {
  for (const auto& s : studio_steps())
    if (s.name == name) return &s;
  return nullptr;
}

}  // namespace tt::ui

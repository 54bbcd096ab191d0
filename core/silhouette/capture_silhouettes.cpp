#include "core/silhouette/capture_silhouettes.hpp"

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <map>

#include <opencv2/imgcodecs.hpp>

#include "core/util/error.hpp"
#include "core/util/parallel.hpp"

namespace tt::silhouette {

const char* to_string(MaskSource s) {
  switch (s) {
    case MaskSource::kMasks: return "masks";
    case MaskSource::kBackground: return "background";
    case MaskSource::kKey: return "key";
  }
  return "?";
}

MaskSource choose_source(const capture::Capture& cap, int c, bool prefer_masks, std::optional<KeyColor>* key) {
  const auto& cam = cap.cameras.at(static_cast<size_t>(c));
  if (prefer_masks && cap.has_masks(c)) return MaskSource::kMasks;
  if (std::filesystem::exists(cap.background_path(c))) return MaskSource::kBackground;
  if (cap.frames.empty()) input_error(cap.root.string() + ": camera " + cam.name + ": capture has no frames");
  const cv::Mat img = cap.load_image(c, 0);
  auto k = learn_key_color(img);
  if (!k)
    input_error(cap.image_path(c, 0).string() + ": camera " + cam.name +
                ": no masks, no background/" + cam.name +
                ".png and no key colour (the image border is not one saturated colour such as a blue or "
                "green backdrop); provide masks/ or a clean plate");
  if (key) *key = k;
  return MaskSource::kKey;
}

namespace {

cv::Mat load_background(const capture::Capture& cap, int c) {
  const auto p = cap.background_path(c);
  cv::Mat b = cv::imread(p.string(), cv::IMREAD_COLOR);
  if (b.empty()) input_error(p.string() + ": unreadable background image (camera " + cap.cameras[static_cast<size_t>(c)].name + ")");
  const auto& cam = cap.cameras[static_cast<size_t>(c)];
  if (b.cols != cam.width || b.rows != cam.height)
    input_error(p.string() + ": background size " + std::to_string(b.cols) + "x" + std::to_string(b.rows) +
                " differs from camera " + cam.name + "'s " + std::to_string(cam.width) + "x" + std::to_string(cam.height));
  return b;
}

struct CameraPlan {
  MaskSource source = MaskSource::kKey;
  std::optional<KeyColor> key;
  cv::Mat background;
};

CameraPlan plan_camera(const capture::Capture& cap, int c, bool prefer_masks) {
  CameraPlan p;
  p.source = choose_source(cap, c, prefer_masks, &p.key);
  if (p.source == MaskSource::kBackground) p.background = load_background(cap, c);
  return p;
}

SegmentResult mask_for(const capture::Capture& cap, int c, int t, const CameraPlan& plan, const SegmentOptions& opt) {
  if (plan.source == MaskSource::kMasks) return {cap.load_mask(c, t), {}};
  const cv::Mat img = cap.load_image(c, t);
  const auto& cam = cap.cameras[static_cast<size_t>(c)];
  if (img.cols != cam.width || img.rows != cam.height)
    input_error(cap.image_path(c, t).string() + ": image size differs from camera " + cam.name + "'s");
  return segment_image_report(img, plan.background, plan.key, opt);
}

void check_camera(const capture::Capture& cap, int c) {
  if (c < 0 || c >= static_cast<int>(cap.cameras.size()))
    input_error(cap.root.string() + ": camera index " + std::to_string(c) + " out of range");
}

}  // namespace

const std::shared_ptr<const Silhouette>& SilhouetteSet::at(int c, int t) const {
  const auto ci = std::find(cameras.begin(), cameras.end(), c);
  const auto ti = std::find(frames.begin(), frames.end(), t);
  if (ci == cameras.end() || ti == frames.end())
    throw std::out_of_range("SilhouetteSet::at: camera " + std::to_string(c) + " frame " + std::to_string(t) + " not loaded");
  return items[static_cast<size_t>(ci - cameras.begin()) * frames.size() + static_cast<size_t>(ti - frames.begin())];
}

SilhouetteSet load_silhouettes(const capture::Capture& cap, const std::vector<int>& cameras,
                               const std::vector<int>& frames, float grow_px, const SegmentOptions& opt,
                               const JobContext& ctx) {
  SilhouetteSet set;
  set.cameras = cameras;
  set.frames = frames;
  std::vector<CameraPlan> plans;
  for (int c : cameras) {
    check_camera(cap, c);
    plans.push_back(plan_camera(cap, c, true));
    set.sources.push_back(plans.back().source);
  }
  for (int t : frames)
    if (t < 0 || t >= static_cast<int>(cap.frames.size()))
      input_error(cap.root.string() + ": frame " + std::to_string(t) + " out of range (capture has " +
                  std::to_string(cap.frames.size()) + " frames)");
  const size_t n = cameras.size() * frames.size();
  set.items.resize(n);
  std::atomic<int> done{0};
  ctx.report(0.0, "silhouettes", std::to_string(n) + " images");
  parallel_for(0, n, [&](size_t i) {
    ctx.check_stop();
    const size_t ci = i / frames.size(), ti = i % frames.size();
    const int c = cameras[ci], t = frames[ti];
    const cv::Mat m = mask_for(cap, c, t, plans[ci], opt).mask;
    const auto& cam = cap.cameras[static_cast<size_t>(c)];
    if (m.cols != cam.width || m.rows != cam.height)
      input_error(cap.mask_path(c, t).string() + ": mask size differs from camera " + cam.name + "'s");
    set.items[i] = std::make_shared<const Silhouette>(Silhouette::from_mask(m).grown(grow_px));
    const int d = ++done;
    ctx.report(static_cast<double>(d) / static_cast<double>(n), "silhouettes",
               std::to_string(d) + "/" + std::to_string(n) + " images");
  });
  ctx.check_stop();
  return set;
}

SegmentReport segment_capture(const capture::Capture& cap, const std::vector<int>& cameras_in, bool overwrite,
                              const SegmentOptions& opt, const JobContext& ctx) {
  std::vector<int> cameras = cameras_in;
  if (cameras.empty())
    for (size_t c = 0; c < cap.cameras.size(); ++c) cameras.push_back(static_cast<int>(c));
  SegmentReport report;
  std::vector<CameraPlan> plans;
  std::vector<int> todo;
  for (int c : cameras) {
    check_camera(cap, c);
    SegmentReport::Camera rc;
    rc.name = cap.cameras[static_cast<size_t>(c)].name;
    if (!overwrite && cap.has_masks(c)) {
      rc.source = MaskSource::kMasks;
      rc.skipped = true;
      report.cameras.push_back(rc);
      continue;
    }
    CameraPlan plan = plan_camera(cap, c, false);  // errors before anything is written
    rc.source = plan.source;
    if (plan.key) rc.key = plan.key->name();
    report.cameras.push_back(rc);
    plans.push_back(std::move(plan));
    todo.push_back(static_cast<int>(report.cameras.size()) - 1);
  }
  const size_t nf = cap.frames.size();
  const size_t n = todo.size() * nf;
  std::vector<double> area(n, 0.0);
  std::vector<std::vector<DroppedRegion>> dropped(n);
  std::atomic<int> done{0};
  ctx.report(0.0, "segment", std::to_string(n) + " images");
  parallel_for(0, n, [&](size_t i) {
    ctx.check_stop();
    const size_t slot = i / nf;
    const int t = static_cast<int>(i % nf);
    const int c = cap.camera_index(report.cameras[static_cast<size_t>(todo[slot])].name);
    SegmentResult r = mask_for(cap, c, t, plans[slot], opt);
    const cv::Mat& m = r.mask;
    dropped[i] = std::move(r.dropped);
    capture::write_mask(cap, c, t, m);  // atomic (temporary file, then rename)
    area[i] = static_cast<double>(cv::countNonZero(m)) / static_cast<double>(m.rows * m.cols);
    const int d = ++done;
    ctx.report(static_cast<double>(d) / static_cast<double>(n), "segment",
               std::to_string(d) + "/" + std::to_string(n) + " masks");
  });
  for (size_t slot = 0; slot < todo.size(); ++slot) {
    auto& rc = report.cameras[static_cast<size_t>(todo[slot])];
    rc.written = static_cast<int>(nf);
    double sum = 0;
    for (size_t t = 0; t < nf; ++t) {
      sum += area[slot * nf + t];
      if (!dropped[slot * nf + t].empty()) rc.dropped.push_back({static_cast<int>(t), dropped[slot * nf + t]});
    }
    rc.mean_area_fraction = nf ? sum / static_cast<double>(nf) : 0.0;
    report.written += rc.written;
  }
  return report;
}

cv::Mat camera_mask(const capture::Capture& cap, int c, int t, const SegmentOptions& opt) {
  check_camera(cap, c);
  return mask_for(cap, c, t, plan_camera(cap, c, true), opt).mask;
}

int fill_missing_masks(const capture::Capture& cap, int c, const SegmentOptions& opt, const JobContext& ctx) {
  check_camera(cap, c);
  if (cap.has_masks(c)) return 0;
  const CameraPlan plan = plan_camera(cap, c, false);
  std::vector<int> missing;
  for (size_t t = 0; t < cap.frames.size(); ++t)
    if (!std::filesystem::exists(cap.mask_path(c, static_cast<int>(t)))) missing.push_back(static_cast<int>(t));
  parallel_for(0, missing.size(), [&](size_t i) {
    ctx.check_stop();
    capture::write_mask(cap, c, missing[i], mask_for(cap, c, missing[i], plan, opt).mask);
  });
  return static_cast<int>(missing.size());
}

namespace {

std::string frame_name(int t) {
  char b[16];
  std::snprintf(b, sizeof b, "%04d", t);
  return b;
}

// "0000-0003, 0007" for sorted frame indices.
std::string frame_ranges(const std::vector<int>& frames) {
  std::string out;
  for (size_t i = 0; i < frames.size();) {
    size_t j = i;
    while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
    if (!out.empty()) out.append(", ");
    out.append(frame_name(frames[i]));
    if (j > i) out.append("-").append(frame_name(frames[j]));
    i = j + 1;
  }
  return out;
}

}  // namespace

std::string dropped_summary(const std::vector<SegmentReport::Camera::Frame>& frames) {
  // Grouped by reason (and side): how many regions, in which frames, how many pixels each frame.
  struct Group {
    int regions = 0;
    long long pixels = 0;
    std::vector<int> frames;
  };
  std::map<std::string, Group> groups;
  for (const auto& f : frames)
    for (const auto& d : f.dropped) {
      std::string what = to_string(d.reason);
      if (!d.side.empty()) what.append(" (").append(d.side).append(")");
      Group& g = groups[what];
      ++g.regions;
      g.pixels += d.pixels;
      if (g.frames.empty() || g.frames.back() != f.frame) g.frames.push_back(f.frame);
    }
  std::string out;
  for (const auto& [what, g] : groups) {
    if (!out.empty()) out.append("; ");
    out.append(std::to_string(g.regions)).append(" ").append(what);
    out.append(g.frames.size() == 1 ? " in frame " : " in frames ").append(frame_ranges(g.frames));
    out.append(", ").append(std::to_string(g.pixels / static_cast<long long>(g.frames.size()))).append(" px per frame");
  }
  return out;
}

}  // namespace tt::silhouette

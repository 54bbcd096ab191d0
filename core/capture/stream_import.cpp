#include "core/capture/stream_import.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/util/error.hpp"

namespace tt::capture {

struct ImageStream::Video {
  cv::VideoCapture cap;
  int next = 0;  // the index the next read returns
};

namespace {

bool is_image_file(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* e : {".png", ".jpg", ".jpeg", ".ppm", ".pgm", ".tif", ".tiff", ".bmp"})
    if (ext == e) return true;
  return false;
}

cv::VideoCapture open_video(const fs::path& path) {
  cv::VideoCapture v;
  try {
    v.open(path.string(), cv::CAP_ANY);
  } catch (const cv::Exception&) {
  }
  if (!v.isOpened()) input_error(path.string() + ": cannot be opened as a video (and it is not a folder of photos)");
  return v;
}

fs::path rig_folder(const fs::path& rig) {
  if (fs::is_regular_file(rig) && rig.filename() == "capture.json") return rig.parent_path().empty() ? "." : rig.parent_path();
  return rig;
}

Eigen::Matrix4d turned(double deg) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

/// Each rig camera's source (by position in opt.sources), InputError for a camera without one,
/// a source for a camera the rig lacks, or two sources for one camera.
std::vector<size_t> source_of_cameras(const Capture& rig, const std::vector<StreamSource>& sources) {
  std::vector<size_t> of(rig.cameras.size(), sources.size());
  for (size_t s = 0; s < sources.size(); ++s) {
    const int c = rig.camera_index(sources[s].camera);
    if (c < 0) input_error("import: the rig has no camera \"" + sources[s].camera + "\" (" + sources[s].path.string() + ")");
    if (of[static_cast<size_t>(c)] != sources.size()) input_error("import: two streams for camera " + sources[s].camera);
    of[static_cast<size_t>(c)] = s;
  }
  for (size_t c = 0; c < of.size(); ++c)
    if (of[c] == sources.size())
      input_error("import: camera " + rig.cameras[c].name + " of the rig has no stream (--video " + rig.cameras[c].name +
                  "=FILE or --photos " + rig.cameras[c].name + "=DIR)");
  return of;
}

/// InputError when a stream lacks a frame the selection needs, or when photo folders of
/// different lengths are matched frame for frame (their photos would not be of one moment).
void check_lengths(const Capture& rig, const std::vector<size_t>& src, const StreamImportOptions& opt,
                   std::vector<std::unique_ptr<ImageStream>>& streams, const std::vector<int>& keep) {
  const auto& s0 = opt.sources[src[0]];
  for (size_t c = 0; c < src.size(); ++c) {
    const auto& s = opt.sources[src[c]];
    const ImageStream& st = *streams[src[c]];
    const int need = keep.back() + s.offset;
    if (keep.front() + s.offset < 0 || need >= st.frame_count())
      input_error(s.path.string() + ": camera " + rig.cameras[c].name + "'s stream holds " + std::to_string(st.frame_count()) +
                  " frames; frame " + std::to_string(keep.size() - 1) + " needs its frame " + std::to_string(need) +
                  " (offset " + std::to_string(s.offset) + ")");
    const ImageStream& st0 = *streams[src[0]];
    if (!st.is_video() && !st0.is_video() && s.offset == s0.offset && st.frame_count() != st0.frame_count())
      input_error("import: cameras with different frame counts: " + rig.cameras[0].name + " " +
                  std::to_string(st0.frame_count()) + " photos (" + s0.path.string() + "), " + rig.cameras[c].name + " " +
                  std::to_string(st.frame_count()) + " (" + s.path.string() + ")");
  }
}

/// Writes every kept frame of every camera into `root` (sizes checked against the cameras').
void write_frames(Capture& cap, const std::vector<size_t>& src, const StreamImportOptions& opt,
                  std::vector<std::unique_ptr<ImageStream>>& streams, const std::vector<int>& keep, const JobContext& ctx) {
  const size_t total = keep.size() * src.size();
  for (size_t t = 0; t < keep.size(); ++t) {
    for (size_t c = 0; c < src.size(); ++c) {
      ctx.check_stop();
      const auto& s = opt.sources[src[c]];
      const int k = keep[t] + s.offset;
      const cv::Mat img = streams[src[c]]->frame(k);
      Camera& cam = cap.cameras[c];
      if (cam.width <= 0 || cam.height <= 0) cam.width = img.cols, cam.height = img.rows;
      if (img.cols != cam.width || img.rows != cam.height)
        input_error(s.path.string() + ": frame " + std::to_string(k) + " is " + std::to_string(img.cols) + "x" +
                    std::to_string(img.rows) + ", camera " + cam.name + " is " + std::to_string(cam.width) + "x" +
                    std::to_string(cam.height));
      write_image(cap, static_cast<int>(c), static_cast<int>(t), img);
      ctx.report(static_cast<double>(t * src.size() + c + 1) / static_cast<double>(total), "import",
                 "frame " + std::to_string(t + 1) + " of " + std::to_string(keep.size()));
    }
  }
}

}  // namespace

ImageStream::ImageStream(const fs::path& path) : path_(path) {
  if (fs::is_directory(path)) {
    for (const auto& e : fs::directory_iterator(path))
      if (e.is_regular_file() && is_image_file(e.path())) photos_.push_back(e.path());
    std::sort(photos_.begin(), photos_.end());
    if (photos_.empty()) input_error(path.string() + ": a folder without images");
    count_ = static_cast<int>(photos_.size());
    return;
  }
  if (!fs::exists(path)) input_error(path.string() + ": no such video file or folder of photos");
  video_ = std::make_unique<Video>();
  video_->cap = open_video(path);
  count_ = static_cast<int>(video_->cap.get(cv::CAP_PROP_FRAME_COUNT));
  fps_ = video_->cap.get(cv::CAP_PROP_FPS);
  if (count_ <= 0) input_error(path.string() + ": the video says it holds no frames");
}

ImageStream::~ImageStream() = default;

cv::Mat ImageStream::frame(int k) {
  if (k < 0 || k >= count_) input_error(path_.string() + ": no frame " + std::to_string(k) + " (it holds " + std::to_string(count_) + ")");
  cv::Mat img;
  if (!is_video()) {
    img = cv::imread(photos_[static_cast<size_t>(k)].string(), cv::IMREAD_COLOR);
    if (img.empty()) input_error(photos_[static_cast<size_t>(k)].string() + ": cannot read image");
    return img;
  }
  if (k < video_->next) {
    video_->cap = open_video(path_);
    video_->next = 0;
  }
  for (; video_->next < k; ++video_->next)
    if (!video_->cap.grab()) break;
  if (video_->next != k || !video_->cap.read(img) || img.empty())
    input_error(path_.string() + ": frame " + std::to_string(k) + " cannot be read (the video ends at frame " +
                std::to_string(video_->next) + ")");
  ++video_->next;
  if (img.channels() == 1) cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
  return img;
}

std::vector<int> select_frames(const FrameSelection& sel, int stream_frames, double fps, int wanted, const std::string& stream) {
  if (sel.first < 0 || sel.first >= stream_frames)
    input_error(stream + ": the first frame " + std::to_string(sel.first) + " is outside the stream's " + std::to_string(stream_frames));
  const int avail = stream_frames - sel.first;
  std::vector<int> keep;
  if (!sel.frames.empty()) {
    for (int k : sel.frames)
      if (k < 0 || k >= stream_frames)
        input_error(stream + ": frame " + std::to_string(k) + " is outside the stream's " + std::to_string(stream_frames));
    keep = sel.frames;
  } else if (sel.every > 0) {
    for (int k = sel.first; k < stream_frames; k += sel.every) keep.push_back(k);
  } else if (sel.every_s > 0) {
    if (!(fps > 0)) input_error(stream + ": --every-s needs a video with a frame rate");
    for (int i = 0;; ++i) {
      const int k = sel.first + static_cast<int>(std::lround(i * sel.every_s * fps));
      if (k >= stream_frames) break;
      keep.push_back(k);
    }
  } else {
    const int n = sel.count > 0 ? sel.count : wanted > 0 ? wanted : avail;
    if (n > avail) input_error(stream + ": " + std::to_string(n) + " frames wanted, the stream holds " + std::to_string(avail) +
                                  (wanted > 0 && sel.count == 0 ? " (the rig has " + std::to_string(wanted) + " turntable poses)" : ""));
    for (int i = 0; i < n; ++i) keep.push_back(sel.first + static_cast<int>(static_cast<long long>(i) * avail / n));
  }
  const size_t limit = static_cast<size_t>(sel.count > 0 ? sel.count : wanted);
  if (limit > 0 && keep.size() > limit) keep.resize(limit);
  if (wanted > 0 && static_cast<int>(keep.size()) < wanted)
    input_error(stream + ": the selection keeps " + std::to_string(keep.size()) + " frames, the rig has " + std::to_string(wanted) +
                " turntable poses");
  if (keep.empty()) input_error(stream + ": the selection keeps no frame");
  return keep;
}

Capture read_rig(const fs::path& rig) { return read_capture(rig_folder(rig)); }

StreamImportReport import_streams(const fs::path& rig_path, const StreamImportOptions& opt, const fs::path& out,
                                  const JobContext& ctx) {
  return import_streams(read_rig(rig_path), opt, out, ctx);
}

StreamImportReport import_streams(const Capture& rig, const StreamImportOptions& opt, const fs::path& out,
                                  const JobContext& ctx) {
  if (fs::exists(out / "capture.json")) input_error(out.string() + ": a capture is there already");
  if (fs::exists(out) && !fs::is_empty(out)) input_error(out.string() + ": not an empty folder");
  const auto src = source_of_cameras(rig, opt.sources);
  std::vector<std::unique_ptr<ImageStream>> streams;
  for (const auto& s : opt.sources) streams.push_back(std::make_unique<ImageStream>(s.path));
  const bool measured = !opt.angles_deg.empty();
  if (measured && opt.angles_deg.size() != opt.selection.frames.size())
    input_error("import: " + std::to_string(opt.angles_deg.size()) + " table angles for " +
                std::to_string(opt.selection.frames.size()) + " frames");
  const int wanted = opt.step_deg != 0 || measured ? 0 : static_cast<int>(rig.frames.size());
  const ImageStream& ref = *streams[src[0]];
  const auto keep = select_frames(opt.selection, ref.frame_count(), ref.fps(), wanted, opt.sources[src[0]].path.string());
  check_lengths(rig, src, opt, streams, keep);
  Capture cap = rig;
  if (opt.step_deg != 0 || measured) {
    cap.frames.clear();
    for (size_t t = 0; t < keep.size(); ++t)
      cap.frames.push_back({static_cast<int>(t), turned(measured ? opt.angles_deg[t] : opt.step_deg * static_cast<double>(t))});
  }
  for (size_t t = 0; t < cap.frames.size(); ++t) cap.frames[t].index = static_cast<int>(t);
  fs::path staging = out;
  staging += ".partial";
  fs::remove_all(staging);
  cap.root = staging;
  try {
    fs::create_directories(staging);
    write_frames(cap, src, opt, streams, keep, ctx);
    write_capture_json(cap);
    if (fs::exists(out)) fs::remove(out);  // an empty folder
    fs::rename(staging, out);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(staging, ec);
    throw;
  }
  StreamImportReport rep;
  rep.frames = static_cast<int>(keep.size());
  for (size_t s = 0; s < opt.sources.size(); ++s) {
    rep.stream_frames.push_back(streams[s]->frame_count());
    rep.first_index.push_back(keep[0] + opt.sources[s].offset);
    char line[160];
    std::snprintf(line, sizeof line, "%s: %d of %d %s kept, from %d to %d", opt.sources[s].camera.c_str(), rep.frames,
                  rep.stream_frames.back(), streams[s]->is_video() ? "video frames" : "photos", rep.first_index.back(),
                  keep.back() + opt.sources[s].offset);
    rep.notes.push_back(line);
  }
  return rep;
}

}  // namespace tt::capture

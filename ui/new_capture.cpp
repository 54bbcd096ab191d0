#include "ui/new_capture.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/calib/rig.hpp"
#include "core/calib/table_angles.hpp"
#include "core/silhouette/capture_silhouettes.hpp"
#include "core/silhouette/segmentation.hpp"
#include "core/util/error.hpp"
#include "core/util/file_io.hpp"

namespace tt::ui {

namespace {

bool parse_double(const std::string& v, double& out) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end || !std::isfinite(x)) return false;
  out = x;
  return true;
}

bool parse_int(const std::string& v, int& out) {
  double x = 0;
  if (!parse_double(v, x) || x != std::floor(x) || std::abs(x) > 1e7) return false;
  out = static_cast<int>(x);
  return true;
}

bool parse_bool(const std::string& v, bool& out) {
  if (v != "true" && v != "false") return false;
  out = v == "true";
  return true;
}

/// The image with the mask's subject tinted and its outline drawn.
cv::Mat overlay_of(const cv::Mat& image, const cv::Mat& mask) {
  cv::Mat out = image.clone();
  cv::Mat tint(image.size(), image.type(), cv::Scalar(60, 200, 60));
  cv::Mat blended;
  cv::addWeighted(image, 0.6, tint, 0.4, 0, blended);
  blended.copyTo(out, mask);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::drawContours(out, contours, -1, cv::Scalar(40, 255, 255), std::max(1, image.cols / 400));
  return out;
}

SegmentPreview segment_preview(const cv::Mat& image, const std::string& background) {
  SegmentPreview p;
  try {
    cv::Mat mask;
    if (!background.empty()) {
      const cv::Mat bg = cv::imread(background, cv::IMREAD_COLOR);
      if (bg.empty()) input_error(background + ": cannot read the clean plate");
      if (bg.size() != image.size()) input_error(background + ": the clean plate's size differs from the stream's");
      mask = silhouette::segment_image(image, bg, std::nullopt);
      p.source = "clean plate";
    } else {
      const auto key = silhouette::learn_key_color(image);
      if (!key) input_error("no clean plate and no key colour along the image border");
      mask = silhouette::segment_image(image, cv::Mat(), key);
      p.source = key->name() + " key";
    }
    p.coverage = static_cast<double>(cv::countNonZero(mask)) / static_cast<double>(mask.total());
    p.overlay = overlay_of(image, mask);
  } catch (const InputError& e) {
    p.error = e.what();
    p.overlay = image.clone();
  }
  return p;
}

// A camera's intrinsics as calibrated here or read from its file; nullopt when neither is given.
std::optional<calib::Intrinsics> known_intrinsics(const DraftCamera& c) {
  if (c.calibrated) return c.calibrated->camera;
  if (!c.intrinsics.empty()) return calib::read_intrinsics(c.intrinsics);
  return std::nullopt;
}

bool set_camera_field(DraftCamera& c, const std::string& f, const std::string& v) {
  if (f == "name") c.name = v;
  else if (f == "role") {
    if (v != "holdout" && v != "reconstruct") return false;
    c.holdout = v == "holdout";
  } else if (f == "stream") c.stream = v;
  else if (f == "intrinsics") c.intrinsics = v;
  else if (f == "board_images") c.board_images = v;
  else if (f == "stereo") c.stereo = v;
  else if (f == "stereo_images") c.stereo_images = v;
  else if (f == "stereo_first_images") c.stereo_first_images = v;
  else if (f == "background") c.background = v;
  else if (f == "offset") return parse_int(v, c.offset);
  else return false;
  return true;
}

}  // namespace

std::vector<fs::path> images_in(const fs::path& dir) {
  if (!fs::is_directory(dir)) input_error(dir.string() + ": not a folder");
  std::vector<fs::path> v;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return std::tolower(ch); });
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" || ext == ".tiff") v.push_back(e.path());
  }
  std::sort(v.begin(), v.end());
  if (v.empty()) input_error(dir.string() + ": no images in this folder");
  return v;
}

NewCaptureDraft::NewCaptureDraft() {
  for (const std::string name : {"L", "R"}) {
    DraftCamera c;
    c.name = name;
    cameras.push_back(std::move(c));
  }
}

bool NewCaptureDraft::set(const std::string& field, const std::string& v, std::string* error) {
  bool ok = true;
  if (field.rfind("camera.", 0) == 0) {
    const auto dot = field.find('.', 7);
    int i = -1;
    ok = dot != std::string::npos && parse_int(field.substr(7, dot - 7), i) && i >= 0 && i < static_cast<int>(cameras.size()) &&
         set_camera_field(cameras[static_cast<size_t>(i)], field.substr(dot + 1), v);
  } else if (field == "cameras") {
    int n = 0;
    ok = parse_int(v, n) && n >= 1 && n <= 16;
    if (ok) cameras.resize(static_cast<size_t>(n));
  } else if (field == "rig") rig_file = v;
  else if (field == "turntable") turntable_file = v;
  else if (field == "turntable_images") turntable_images = v;
  else if (field == "board") board = v;
  else if (field == "square") ok = parse_double(v, square_m) && square_m > 0;
  else if (field == "charuco") ok = parse_bool(v, charuco);
  else if (field == "board_thickness") ok = parse_double(v, board_thickness_m);
  else if (field == "constant_step") ok = parse_bool(v, constant_step);
  else if (field == "every") ok = parse_int(v, selection.every) && selection.every >= 0;
  else if (field == "every_s") ok = parse_double(v, selection.every_s) && selection.every_s >= 0;
  else if (field == "frames") ok = parse_int(v, selection.count) && selection.count >= 0;
  else if (field == "first") ok = parse_int(v, selection.first) && selection.first >= 0;
  else if (field == "step_deg") ok = parse_double(v, step_deg);
  else if (field == "sync_by_table") ok = parse_bool(v, sync_by_table);
  else if (field == "every_deg") ok = parse_double(v, every_deg) && every_deg >= 0;
  else if (field == "angle_camera") angle_camera = v;
  else if (field == "out") out = v;
  else if (field == "segment") ok = parse_bool(v, segment);
  else ok = false;
  if (!ok && error) *error = "new capture: bad field or value: " + field + " " + v;
  if (ok && (field == "every" || field == "every_s" || field == "frames" || field == "first" || field == "step_deg" ||
             field == "every_deg" || field == "angle_camera" || field.rfind("camera.", 0) == 0))
    clear_table_frames();
  return ok;
}

calib::BoardSpec NewCaptureDraft::board_spec() const {
  calib::BoardSpec b;
  b.kind = charuco ? calib::BoardSpec::Kind::kCharuco : calib::BoardSpec::Kind::kChessboard;
  b.size = calib::parse_board_size(board);
  b.square_m = square_m;
  return b;
}

void NewCaptureDraft::inspect_streams(const JobContext& ctx) {
  for (size_t i = 0; i < cameras.size(); ++i) {
    ctx.check_stop();
    DraftCamera& c = cameras[i];
    if (c.stream.empty()) input_error("camera " + c.name + ": no stream (a video file or a folder of photos)");
    capture::ImageStream s(c.stream);
    c.stream_frames = s.frame_count();
    c.fps = s.fps();
    c.first_image = s.frame(std::clamp(selection.first + c.offset, 0, s.frame_count() - 1));
    c.stream_size = c.first_image.size();
    ctx.report(static_cast<double>(i + 1) / static_cast<double>(cameras.size()), "streams", c.name);
  }
}

void NewCaptureDraft::calibrate_intrinsics(size_t camera, const JobContext& ctx) {
  DraftCamera& c = cameras.at(camera);
  const auto files = images_in(c.board_images);
  const calib::BoardSpec spec = board_spec();
  c.calibrated = calib::calibrate_intrinsics(files, spec, {}, ctx);
  c.board_views.clear();
  for (const auto& f : files) {
    cv::Mat img = cv::imread(f.string(), cv::IMREAD_COLOR);
    if (img.empty()) continue;
    if (const auto v = calib::detect_board(img, spec))
      for (const auto& p : v->image) cv::circle(img, p, std::max(2, img.cols / 200), cv::Scalar(0, 0, 255), 2);
    c.board_views.push_back(img);
  }
}

void NewCaptureDraft::calibrate_turntable(const JobContext& ctx) {
  if (turntable_images.empty()) input_error("turntable: give a folder of pictures of the board lying on the table");
  const DraftCamera& c = cameras.at(0);
  const auto known = known_intrinsics(c);
  if (!known) input_error("turntable: camera " + c.name + " needs its intrinsics first (a file, or calibrate it from board pictures)");
  const calib::Intrinsics& in = *known;
  calib::TurntableOptions opt;
  opt.board_thickness_m = board_thickness_m;
  opt.constant_step = constant_step;
  turntable_ = calib::calibrate_turntable(images_in(turntable_images), board_spec(), in, opt, ctx);
}

void NewCaptureDraft::calibrate_stereo(size_t camera, const JobContext& ctx) {
  if (camera == 0 || camera >= cameras.size()) input_error("stereo: the first camera's pose is the rig's own");
  DraftCamera& c = cameras[camera];
  const DraftCamera& first = cameras[0];
  if (c.stereo_images.empty() || c.stereo_first_images.empty())
    input_error("stereo " + c.name + ": give its board pictures and " + first.name + "'s of the same moments");
  const auto mine = images_in(c.stereo_images), theirs = images_in(c.stereo_first_images);
  if (mine.size() != theirs.size())
    input_error("stereo " + c.name + ": " + std::to_string(mine.size()) + " pictures of " + c.name + " but " + std::to_string(theirs.size()) +
                " of " + first.name + " (they are paired in name order)");
  const auto in_first = known_intrinsics(first), in_mine = known_intrinsics(c);
  c.stereo_calibrated = calib::calibrate_stereo(theirs, mine, board_spec(), in_first ? &*in_first : nullptr,
                                                in_mine ? &*in_mine : nullptr, ctx);
}

void NewCaptureDraft::assemble() {
  if (!rig_file.empty()) {
    fs::path p = rig_file;
    if (p.filename() == "capture.json") p = p.parent_path();
    rig_ = capture::read_capture(p);
    return;
  }
  std::vector<calib::RigCamera> rc;
  for (size_t i = 0; i < cameras.size(); ++i) {
    const DraftCamera& c = cameras[i];
    calib::RigCamera r;
    r.name = c.name;
    r.role = c.holdout ? capture::CameraRole::kHoldout : capture::CameraRole::kReconstruct;
    // Without its own calibration, a camera has the intrinsics its stereo calibration found.
    auto known = known_intrinsics(c);
    if (!known && i > 0 && c.stereo_calibrated) known = c.stereo_calibrated->right;
    if (!known) input_error("camera " + c.name + ": no intrinsics (a file, or calibrate it from board pictures)");
    r.intrinsics = *known;
    if (r.intrinsics.size.width <= 0 && c.stream_size.width > 0) r.intrinsics.size = c.stream_size;
    if (i > 0) {
      if (c.stereo_calibrated)
        r.from_table_camera = calib::stereo_pose(c.stereo_calibrated->R, c.stereo_calibrated->T, "stereo " + c.name);
      else if (!c.stereo.empty())
        r.from_table_camera = calib::read_stereo_pose(c.stereo);
      else
        input_error("camera " + c.name + ": no pose from " + cameras[0].name + " (a stereo file, or calibrate it from board pictures)");
    }
    rc.push_back(r);
  }
  Eigen::Matrix4d w2c;
  std::vector<capture::Frame> frames;
  if (turntable_) {
    w2c = turntable_->world_to_camera;
    for (size_t t = 0; t < turntable_->frames.size(); ++t) frames.push_back({static_cast<int>(t), turntable_->table_to_world(t)});
  } else if (!turntable_file.empty()) {
    calib::read_turntable_file(turntable_file, w2c, frames);
  } else {
    input_error("the table: give the first camera's turntable calibration (a file, or calibrate it from board pictures)");
  }
  rig_ = calib::assemble_rig(rc, w2c, frames);
}

capture::StreamImportOptions NewCaptureDraft::import_options() const {
  capture::StreamImportOptions o;
  for (const auto& c : cameras) o.sources.push_back({c.name, c.stream, c.offset});
  o.selection = selection;
  o.step_deg = step_deg;
  o.angles_deg = table_angles_;
  return o;
}

void NewCaptureDraft::clear_table_frames() {
  selection.frames.clear();
  table_angles_.clear();
}

void NewCaptureDraft::find_by_table(const JobContext& ctx) {
  if (!sync_by_table && every_deg <= 0) input_error("board on the table: choose sync by the table or a step in degrees");
  if (!rig_) assemble();
  clear_table_frames();
  capture::StreamImportOptions o = import_options();
  table_notes_ = calib::apply_table_angles(*rig_, board_spec(), {sync_by_table, every_deg, angle_camera}, o, ctx);
  for (auto& c : cameras)
    for (const auto& s : o.sources)
      if (s.camera == c.name) c.offset = s.offset;
  selection.frames = o.selection.frames;
  table_angles_ = o.angles_deg;
}

std::vector<int> NewCaptureDraft::kept_frames() const {
  if (!rig_ || cameras.empty() || cameras[0].stream_frames <= 0) return {};
  const int wanted = step_deg != 0 || !table_angles_.empty() ? 0 : static_cast<int>(rig_->frames.size());
  return capture::select_frames(selection, cameras[0].stream_frames, cameras[0].fps, wanted, cameras[0].stream);
}

void NewCaptureDraft::preview(int frame, const JobContext& ctx) {
  const auto keep = kept_frames();
  if (keep.empty()) input_error("preview: inspect the streams and assemble the rig first");
  preview_frame_ = std::clamp(frame, 0, static_cast<int>(keep.size()) - 1);
  previews_.clear();
  for (const auto& c : cameras) {
    ctx.check_stop();
    capture::ImageStream s(c.stream);
    previews_.push_back(segment_preview(s.frame(keep[static_cast<size_t>(preview_frame_)] + c.offset), c.background));
  }
}

fs::path NewCaptureDraft::write(const JobContext& ctx) {
  if (out.empty()) input_error("write: choose the capture folder to write");
  if (!rig_) assemble();
  capture::Capture rig = *rig_;
  for (size_t i = 0; i < cameras.size() && i < rig.cameras.size(); ++i)  // the roles as set here
    if (rig.camera_index(cameras[i].name) >= 0)
      rig.cameras[static_cast<size_t>(rig.camera_index(cameras[i].name))].role =
          cameras[i].holdout ? capture::CameraRole::kHoldout : capture::CameraRole::kReconstruct;
  capture::import_streams(rig, import_options(), out, ctx);
  const capture::Capture cap = capture::read_capture(out);
  for (size_t c = 0; c < cameras.size(); ++c) {
    if (cameras[c].background.empty()) continue;
    fs::create_directories(cap.background_path(cap.camera_index(cameras[c].name)).parent_path());
    fs::copy_file(cameras[c].background, cap.background_path(cap.camera_index(cameras[c].name)), fs::copy_options::overwrite_existing);
  }
  if (segment) silhouette::segment_capture(cap, {}, false, {}, ctx);
  return out;
}

}  // namespace tt::ui

#include "core/capture/capture.hpp"

#include "core/capture/intrinsics_file.hpp"

#include <cmath>
#include <cstdint>
#include <fstream>
#include <iomanip>
#include <regex>
#include <sstream>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/util/error.hpp"
#include "core/util/file_io.hpp"

namespace tt::capture {

using nlohmann::json;

namespace {

std::string frame_name(int t) {
  std::ostringstream s;
  s << std::setw(4) << std::setfill('0') << t;
  return s.str();
}

struct Ctx {
  std::string file;
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    input_error(file + ": " + where + ": " + what);
  }
};

double number(const Ctx& ctx, const json& j, const std::string& where) {
  if (!j.is_number()) ctx.fail(where, "expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) ctx.fail(where, "non-finite number");
  return v;
}

const json& key(const Ctx& ctx, const json& obj, const std::string& k, const std::string& where) {
  if (!obj.is_object()) ctx.fail(where, "expected an object");
  auto it = obj.find(k);
  if (it == obj.end()) ctx.fail(where, "missing key \"" + k + "\"");
  return *it;
}

template <int R, int C>
Eigen::Matrix<double, R, C> matrix(const Ctx& ctx, const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != R) ctx.fail(where, "expected a " + std::to_string(R) + "x" + std::to_string(C) + " matrix");
  Eigen::Matrix<double, R, C> m;
  for (int r = 0; r < R; ++r) {
    if (!j[r].is_array() || j[r].size() != C)
      ctx.fail(where, "expected a " + std::to_string(R) + "x" + std::to_string(C) + " matrix");
    for (int c = 0; c < C; ++c)
      m(r, c) = number(ctx, j[r][c], where + "[" + std::to_string(r) + "][" + std::to_string(c) + "]");
  }
  return m;
}

void check_rigid(const Ctx& ctx, const Eigen::Matrix4d& m, const std::string& where) {
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-4 ||
      std::abs(R.determinant() - 1.0) > 1e-4)
    ctx.fail(where, "rotation is not orthonormal with determinant +1");
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
    ctx.fail(where, "last row must be [0, 0, 0, 1]");
}

json matrix_json(const Eigen::MatrixXd& m) {
  json a = json::array();
  for (int r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    a.push_back(row);
  }
  return a;
}

}  // namespace

int Capture::camera_index(const std::string& name) const {
  for (size_t i = 0; i < cameras.size(); ++i)
    if (cameras[i].name == name) return static_cast<int>(i);
  return -1;
}

std::vector<int> Capture::reconstruct_cameras() const {
  std::vector<int> r;
  for (size_t i = 0; i < cameras.size(); ++i)
    if (!cameras[i].is_holdout()) r.push_back(static_cast<int>(i));
  return r;
}

std::vector<int> Capture::holdout_cameras() const {
  std::vector<int> r;
  for (size_t i = 0; i < cameras.size(); ++i)
    if (cameras[i].is_holdout()) r.push_back(static_cast<int>(i));
  return r;
}

Eigen::Matrix4d Capture::camera_from_table(int c, int t) const {
  return cameras.at(c).world_to_camera * frames.at(t).table_to_world;
}

fs::path Capture::image_path(int c, int t) const {
  const fs::path dir = root / "images" / cameras.at(c).name;
  const fs::path png = dir / (frame_name(t) + ".png");
  if (fs::exists(png)) return png;
  for (const char* ext : {".jpg", ".jpeg", ".JPG", ".PNG"}) {
    const fs::path p = dir / (frame_name(t) + ext);
    if (fs::exists(p)) return p;
  }
  return png;
}

fs::path Capture::mask_path(int c, int t) const {
  return root / "masks" / cameras.at(c).name / (frame_name(t) + ".png");
}

fs::path Capture::background_path(int c) const {
  return root / "background" / (cameras.at(c).name + ".png");
}

bool Capture::has_masks(int c) const {
  for (size_t t = 0; t < frames.size(); ++t)
    if (!fs::exists(mask_path(c, static_cast<int>(t)))) return false;
  return !frames.empty();
}

bool Capture::has_ground_truth() const { return fs::is_directory(root / "ground_truth"); }

namespace {

bool is_png(std::string_view b) { return b.size() >= 8 && b.substr(0, 8) == "\x89PNG\r\n\x1a\n"; }

/// Width and height from a PNG's IHDR chunk (bytes 16-23, big-endian); nullopt when short.
std::optional<cv::Size> png_header_size(std::string_view b) {
  if (!is_png(b) || b.size() < 24 || b.substr(12, 4) != "IHDR") return std::nullopt;
  const auto be32 = [&](size_t o) {
    std::uint32_t v = 0;
    for (size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<unsigned char>(b[o + k]);
    return v;
  };
  const std::uint32_t w = be32(16), h = be32(20);
  if (w == 0 || h == 0 || w > (1u << 30) || h > (1u << 30)) return std::nullopt;
  return cv::Size(static_cast<int>(w), static_cast<int>(h));
}

/// Reads an image file (what: "image", "mask"; t < 0: not a frame's). A PNG is checked before it is decoded: its
/// header's size against the camera's (a huge claimed size is not allocated) and its end (a
/// truncated file lacks the IEND chunk); OpenCV would only log such failures.
cv::Mat read_checked(const fs::path& p, int flags, const std::string& what, const Camera& cam, int t) {
  const std::string at = " (camera " + cam.name + (t >= 0 ? ", frame " + std::to_string(t) : std::string()) + ")";
  if (!fs::is_regular_file(p)) input_error(p.string() + ": missing " + what + at);
  const std::string bytes = read_file(p);
  if (!is_png(bytes)) {  // JPEG, or another format under a .png name: OpenCV tells by content
    cv::Mat img = cv::imread(p.string(), flags);
    if (img.empty()) input_error(p.string() + ": unreadable " + what + " (not a PNG, JPEG or other image OpenCV reads)" + at);
    return img;
  }
  const auto size = png_header_size(bytes);
  if (!size) input_error(p.string() + ": truncated or malformed PNG header" + at);
  if (size->width != cam.width || size->height != cam.height)
    input_error(p.string() + ": " + what + " is " + std::to_string(size->width) + "x" + std::to_string(size->height) +
                ", camera " + cam.name + " is " + std::to_string(cam.width) + "x" + std::to_string(cam.height) + at);
  const size_t tail = std::min<size_t>(bytes.size(), 256);
  if (std::string_view(bytes).substr(bytes.size() - tail).find("IEND") == std::string_view::npos)
    input_error(p.string() + ": truncated PNG (the file ends before its IEND chunk)" + at);
  cv::Mat img = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data())), flags);
  if (img.empty()) input_error(p.string() + ": corrupt PNG data" + at);
  return img;
}

}  // namespace

cv::Mat Capture::load_image(int c, int t) const {
  return read_checked(image_path(c, t), cv::IMREAD_COLOR, "image", cameras.at(static_cast<size_t>(c)), t);
}

cv::Size Capture::image_size(int c, int t) const {
  const fs::path p = image_path(c, t);
  if (p.extension() != ".png" && p.extension() != ".PNG") return load_image(c, t).size();
  // The header and the last 256 bytes (IEND) only: a truncated file fails here, not minutes later.
  std::ifstream f(p, std::ios::binary | std::ios::ate);
  const auto n = static_cast<std::streamoff>(f.tellg());
  std::string head(24, '\0'), tail(static_cast<size_t>(std::min<std::streamoff>(n, 256)), '\0');
  f.seekg(0);
  f.read(head.data(), 24);
  f.seekg(n - static_cast<std::streamoff>(tail.size()));
  f.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  const auto s = png_header_size(head);
  if (!f || !s || tail.find("IEND") == std::string::npos) return load_image(c, t).size();  // load_image says why
  return *s;
}

cv::Mat Capture::load_mask(int c, int t) const {
  const fs::path p = mask_path(c, t);
  cv::Mat m = read_checked(p, cv::IMREAD_UNCHANGED, "mask", cameras.at(static_cast<size_t>(c)), t);
  if (m.depth() != CV_8U)
    input_error(p.string() + ": mask is not 8-bit (camera " + cameras.at(c).name + ", frame " + std::to_string(t) + ")");
  if (m.channels() == 3) cv::extractChannel(m, m, 0);
  else if (m.channels() == 4) cv::extractChannel(m, m, 0);
  cv::Mat out;
  cv::threshold(m, out, 127, 255, cv::THRESH_BINARY);
  return out;
}

Capture read_capture(const fs::path& folder) {
  Capture cap;
  cap.root = folder;
  const fs::path file = folder / "capture.json";
  if (!fs::is_directory(folder)) input_error(folder.string() + ": not a folder");
  if (!fs::exists(file)) input_error(file.string() + ": missing (not a capture folder)");
  const json j = read_json(file);
  Ctx ctx{file.string()};
  if (!j.is_object()) ctx.fail("top level", "expected an object");
  if (j.contains("format") && j["format"] != "turntable-capture")
    ctx.fail("format", "expected \"turntable-capture\"");
  if (j.contains("version") && (!j["version"].is_number_integer() || j["version"].get<int>() != 1))
    ctx.fail("version", "unsupported version (expected 1)");
  const json& cams = key(ctx, j, "cameras", "top level");
  if (!cams.is_array() || cams.empty()) ctx.fail("cameras", "expected a non-empty array");
  static const std::regex name_re("^[A-Za-z0-9_-]+$");
  for (size_t i = 0; i < cams.size(); ++i) {
    const json& cj = cams[i];
    std::string where = "cameras[" + std::to_string(i) + "]";
    Camera cam;
    const json& nm = key(ctx, cj, "name", where);
    if (!nm.is_string() || !std::regex_match(nm.get<std::string>(), name_re))
      ctx.fail(where + ".name", "expected letters, digits, _ or -");
    cam.name = nm.get<std::string>();
    where = "camera " + cam.name;
    if (cap.camera_index(cam.name) >= 0) ctx.fail(where, "duplicate camera name");
    if (cj.contains("role")) {
      const json& r = cj["role"];
      if (r == "reconstruct") cam.role = CameraRole::kReconstruct;
      else if (r == "holdout") cam.role = CameraRole::kHoldout;
      else ctx.fail(where + ".role", "expected \"reconstruct\" or \"holdout\"");
    }
    // K, distortion and the image size inline, or from an OpenCV intrinsics file.
    const bool from_file = cj.contains("intrinsics");
    if (from_file) {
      if (!cj["intrinsics"].is_string()) ctx.fail(where + ".intrinsics", "expected a file name (relative to the capture)");
      read_intrinsics_file(folder / cj["intrinsics"].get<std::string>(), cam);
    }
    if (!from_file || cj.contains("width") || cj.contains("height")) {
      const double w = number(ctx, key(ctx, cj, "width", where), where + ".width");
      const double h = number(ctx, key(ctx, cj, "height", where), where + ".height");
      if (w < 1 || h < 1 || w != std::floor(w) || h != std::floor(h))
        ctx.fail(where + ".width/height", "expected positive integers");
      cam.width = static_cast<int>(w);
      cam.height = static_cast<int>(h);
    }
    if (cam.width < 1) ctx.fail(where + ".intrinsics", "the file gives no image size: give width and height");
    if (!from_file) cam.K = matrix<3, 3>(ctx, key(ctx, cj, "K", where), where + ".K");
    if (cam.K(0, 0) <= 0 || cam.K(1, 1) <= 0 || cam.K(1, 0) != 0 || cam.K(2, 0) != 0 || cam.K(2, 1) != 0 ||
        cam.K(2, 2) != 1)
      ctx.fail(where + ".K", "expected [[fx, s, cx], [0, fy, cy], [0, 0, 1]] with fx, fy > 0");
    if (!from_file && cj.contains("distortion") && !cj["distortion"].is_null()) {
      const json& d = cj["distortion"];
      if (!d.is_array() || !(d.size() == 4 || d.size() == 5 || d.size() == 8 || d.size() == 12))
        ctx.fail(where + ".distortion", "expected 4, 5, 8 or 12 coefficients");
      for (size_t k = 0; k < d.size(); ++k)
        cam.distortion.push_back(number(ctx, d[k], where + ".distortion[" + std::to_string(k) + "]"));
    }
    cam.world_to_camera = matrix<4, 4>(ctx, key(ctx, cj, "world_to_camera", where), where + ".world_to_camera");
    check_rigid(ctx, cam.world_to_camera, where + ".world_to_camera");
    cap.cameras.push_back(cam);
  }
  const json& frames = key(ctx, j, "frames", "top level");
  if (!frames.is_array() || frames.empty()) ctx.fail("frames", "expected a non-empty array");
  for (size_t i = 0; i < frames.size(); ++i) {
    const json& fj = frames[i];
    const std::string where = "frames[" + std::to_string(i) + "]";
    Frame f;
    const double idx = number(ctx, key(ctx, fj, "index", where), where + ".index");
    if (idx != static_cast<double>(i))
      ctx.fail(where + ".index", "frame indices must count from 0 without gaps (expected " +
                                     std::to_string(i) + ", found " + std::to_string(static_cast<long long>(idx)) + ")");
    f.index = static_cast<int>(i);
    f.table_to_world = matrix<4, 4>(ctx, key(ctx, fj, "table_to_world", where), where + ".table_to_world");
    check_rigid(ctx, f.table_to_world, where + ".table_to_world");
    cap.frames.push_back(f);
  }
  cap.extra = j;
  for (const char* k : {"format", "version", "cameras", "frames"}) cap.extra.erase(k);
  return cap;
}

void validate_images(const Capture& cap) {
  for (size_t c = 0; c < cap.cameras.size(); ++c) {
    const Camera& cam = cap.cameras[c];
    const bool masks = fs::is_directory(cap.root / "masks" / cam.name);
    for (size_t t = 0; t < cap.frames.size(); ++t) {
      const int ci = static_cast<int>(c), ti = static_cast<int>(t);
      const cv::Mat img = cap.load_image(ci, ti);
      if (img.cols != cam.width || img.rows != cam.height)
        input_error(cap.image_path(ci, ti).string() + ": image is " + std::to_string(img.cols) + "x" +
                    std::to_string(img.rows) + ", camera " + cam.name + " is " + std::to_string(cam.width) +
                    "x" + std::to_string(cam.height));
      if (masks) {
        const cv::Mat m = cap.load_mask(ci, ti);
        if (m.cols != cam.width || m.rows != cam.height)
          input_error(cap.mask_path(ci, ti).string() + ": mask is " + std::to_string(m.cols) + "x" +
                      std::to_string(m.rows) + ", camera " + cam.name + " is " + std::to_string(cam.width) + "x" +
                      std::to_string(cam.height));
      }
    }
    const fs::path bg = cap.background_path(static_cast<int>(c));
    if (fs::exists(bg)) {
      const cv::Mat b = read_checked(bg, cv::IMREAD_COLOR, "background", cam, -1);
      if (b.cols != cam.width || b.rows != cam.height)
        input_error(bg.string() + ": background size differs from camera " + cam.name + "'s");
    }
  }
}

json capture_to_json(const Capture& cap) {
  json j = cap.extra.is_object() ? cap.extra : json::object();
  j["format"] = "turntable-capture";
  j["version"] = 1;
  json cams = json::array();
  for (const Camera& c : cap.cameras) {
    json cj;
    cj["name"] = c.name;
    cj["role"] = c.is_holdout() ? "holdout" : "reconstruct";
    cj["width"] = c.width;
    cj["height"] = c.height;
    cj["K"] = matrix_json(c.K);
    if (!c.distortion.empty()) cj["distortion"] = c.distortion;
    cj["world_to_camera"] = matrix_json(c.world_to_camera);
    cams.push_back(cj);
  }
  j["cameras"] = cams;
  json frames = json::array();
  for (const Frame& f : cap.frames) frames.push_back({{"index", f.index}, {"table_to_world", matrix_json(f.table_to_world)}});
  j["frames"] = frames;
  return j;
}

void write_capture_json(const Capture& cap) { write_json_atomic(cap.root / "capture.json", capture_to_json(cap)); }

namespace {
void write_png(const fs::path& p, const cv::Mat& m) {
  std::vector<uchar> buf;
  if (!cv::imencode(".png", m, buf)) throw std::runtime_error("cannot encode " + p.string());
  write_file_atomic(p, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}
}  // namespace

void write_image(const Capture& cap, int c, int t, const cv::Mat& bgr) {
  write_png(cap.root / "images" / cap.cameras.at(c).name / (frame_name(t) + ".png"), bgr);
}

void write_mask(const Capture& cap, int c, int t, const cv::Mat& mask) { write_png(cap.mask_path(c, t), mask); }

TurntableMotion estimate_turntable_motion(const Capture& cap) {
  TurntableMotion m;
  if (cap.frames.size() < 2) return m;
  std::vector<double> steps;
  Eigen::Vector3d axis_sum = Eigen::Vector3d::Zero();
  for (size_t t = 1; t < cap.frames.size(); ++t) {
    const Eigen::Matrix4d rel = cap.frames[t].table_to_world * cap.frames[t - 1].table_to_world.inverse();
    const Eigen::AngleAxisd aa(Eigen::Matrix3d(rel.topLeftCorner<3, 3>()));
    double ang = aa.angle();
    Eigen::Vector3d ax = aa.axis();
    if (ax.z() < 0) { ax = -ax; ang = -ang; }
    steps.push_back(ang * 180.0 / M_PI);
    if (std::abs(aa.angle()) > 1e-9) axis_sum += ax;
  }
  double mean = 0;
  for (double s : steps) mean += s;
  mean /= static_cast<double>(steps.size());
  double spread = 0;
  for (double s : steps) spread = std::max(spread, std::abs(s - mean));
  m.step_deg = mean;
  m.step_deg_spread = spread;
  m.steps_deg = std::move(steps);
  if (axis_sum.norm() > 0) m.axis_world = axis_sum.normalized();
  m.valid = true;
  return m;
}

json summarise(const Capture& cap) {
  json s;
  s["capture"] = cap.root.string();
  s["frames"] = cap.frames.size();
  json cams = json::array();
  for (size_t c = 0; c < cap.cameras.size(); ++c) {
    const Camera& cam = cap.cameras[c];
    const Eigen::Vector3d C = cam.center_world();
    cams.push_back({{"name", cam.name},
                    {"role", cam.is_holdout() ? "holdout" : "reconstruct"},
                    {"width", cam.width},
                    {"height", cam.height},
                    {"focal_px", cam.K(0, 0)},
                    {"distortion", !cam.distortion.empty()},
                    {"center_world_m", {C.x(), C.y(), C.z()}},
                    {"masks", cap.has_masks(static_cast<int>(c))},
                    {"background", fs::exists(cap.background_path(static_cast<int>(c)))}});
  }
  s["cameras"] = cams;
  const TurntableMotion m = estimate_turntable_motion(cap);
  if (m.valid) {
    s["turntable"] = {{"step_deg", m.step_deg},
                      {"step_deg_spread", m.step_deg_spread},
                      {"total_deg", m.step_deg * static_cast<double>(cap.frames.size() - 1)},
                      {"axis_world", {m.axis_world.x(), m.axis_world.y(), m.axis_world.z()}}};
  } else {
    s["turntable"] = nullptr;
  }
  s["ground_truth"] = cap.has_ground_truth();
  return s;
}

std::string summary_text(const json& s) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(2);
  o << "capture " << s["capture"].get<std::string>() << "\n";
  o << "  frames: " << s["frames"].get<int>() << "\n";
  o << "  cameras:\n";
  for (const auto& c : s["cameras"]) {
    const auto& C = c["center_world_m"];
    o << "    " << std::left << std::setw(8) << c["name"].get<std::string>() << std::right << " "
      << std::setw(11) << c["role"].get<std::string>() << "  " << c["width"].get<int>() << "x"
      << c["height"].get<int>() << "  f=" << c["focal_px"].get<double>() << " px  centre ("
      << C[0].get<double>() << ", " << C[1].get<double>() << ", " << C[2].get<double>() << ") m"
      << "  masks: " << (c["masks"].get<bool>() ? "yes" : "no")
      << (c["background"].get<bool>() ? "  background: yes" : "") << (c["distortion"].get<bool>() ? "  distorted" : "")
      << "\n";
  }
  if (s["turntable"].is_null()) {
    o << "  turntable: single frame\n";
  } else {
    const auto& t = s["turntable"];
    const auto& a = t["axis_world"];
    o << "  turntable: step " << t["step_deg"].get<double>() << " deg (spread " << t["step_deg_spread"].get<double>()
      << "), " << t["total_deg"].get<double>() << " deg in all, axis (" << std::setprecision(3) << a[0].get<double>()
      << ", " << a[1].get<double>() << ", " << a[2].get<double>() << ")\n";
  }
  o << "  ground truth: " << (s["ground_truth"].get<bool>() ? "yes" : "no") << "\n";
  return o.str();
}

}  // namespace tt::capture

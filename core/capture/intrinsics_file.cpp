#include "core/capture/intrinsics_file.hpp"

#include <cctype>
#include <string>
#include <string_view>

#include <opencv2/core.hpp>

#include "core/util/error.hpp"
#include "core/util/file_io.hpp"

namespace tt::capture {

namespace {
cv::Mat read_matrix(const cv::FileStorage& in, const std::filesystem::path& file, const std::string& key) {
  cv::Mat m;
  try {
    in[key] >> m;
  } catch (const cv::Exception& e) {
    input_error(file.string() + ": \"" + key + "\" is not a matrix (" + e.msg + ")");
  }
  if (m.empty()) input_error(file.string() + ": no \"" + key + "\" matrix");
  m.convertTo(m, CV_64F);
  return m;
}
/// OpenCV 4.6's XML parser reads past the end of a file cut off inside a tag, and past a NUL byte
/// (segfaults in libopencv_core), so such files are refused before OpenCV sees them.
void check_xml_not_cut(const std::filesystem::path& file, const std::string& text) {
  if (text.find('\0') != std::string::npos) input_error(file.string() + ": a NUL byte (not a text file)");
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos || text.compare(first, 5, "<?xml") != 0) return;
  const auto open = text.rfind('<'), close = text.rfind('>');
  if (close == std::string::npos || open > close) input_error(file.string() + ": XML cut short inside a tag");
}

/// Whether position i starts a YAML node: only spaces between it and the line's start, an
/// indicator (`:` `,` `[` `{` `-` `?`) or a tag (`!!opencv-matrix `). Elsewhere a quote or a
/// bracket is a character of a plain scalar (`O'Brien [lab`).
bool starts_node(const std::string& text, size_t i) {
  while (i > 0 && (text[i - 1] == ' ' || text[i - 1] == '\t')) --i;
  if (i == 0 || std::string_view("\n:,[{-?").find(text[i - 1]) != std::string_view::npos) return true;
  size_t w = i;
  while (w > 0 && !std::isspace(static_cast<unsigned char>(text[w - 1]))) --w;
  return text[w] == '!' && w < i;
}

/// OpenCV 4.6's YAML parser runs for minutes on some text whose flow collections do not close
/// (fuzz findings: `{...}}`, `{..., 1] 320, ...`). Every file OpenCV writes closes each `[` and
/// `{` it opens, so a file that does not is refused first: within a flow collection every
/// bracket counts; outside one, an opening bracket counts where it starts a node, and a closing
/// one right after a closed collection (`}}`) is an error.
void check_flow_brackets_balance(const std::filesystem::path& file, const std::string& text) {
  std::string open;  // the flow collections not closed yet
  int line = 1;
  char quote = 0, last = '\n';  // the open quote; the last character outside quotes and spaces
  bool comment = false;
  const auto fail = [&](const std::string& what) { input_error(file.string() + ":" + std::to_string(line) + ": " + what + " (malformed)"); };
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      comment = false;
      last = '\n';
      continue;
    }
    if (comment) continue;
    if (quote) {
      if (quote == '"' && c == '\\') ++i;
      else if (c == quote) quote = 0;
      continue;
    }
    if (c == ' ' || c == '\t') continue;
    if ((c == '"' || c == '\'') && starts_node(text, i)) quote = c;
    else if (c == '#' && std::isspace(static_cast<unsigned char>(i ? text[i - 1] : ' '))) comment = true;
    else if ((c == '[' || c == '{') && (!open.empty() || starts_node(text, i))) open.push_back(c);
    else if ((c == ']' || c == '}') && (!open.empty() || last == ']' || last == '}')) {
      if (open.empty() || open.back() != (c == ']' ? '[' : '{')) fail("'" + std::string(1, c) + "' closes nothing");
      open.pop_back();
    }
    last = c;
  }
  if (!open.empty()) fail("a '" + std::string(1, open.back()) + "' is never closed");
}

void check_text(const std::filesystem::path& file) {
  const std::string text = read_file(file);
  check_xml_not_cut(file, text);
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text.compare(first, 5, "<?xml") != 0) check_flow_brackets_balance(file, text);
}
}  // namespace

cv::FileStorage open_opencv_file(const std::filesystem::path& file, const std::string& what) {
  if (std::filesystem::is_regular_file(file)) check_text(file);
  cv::FileStorage in;
  try {
    in.open(file.string(), cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    input_error(file.string() + ": not " + what + " (" + e.msg + ")");
  } catch (const std::exception& e) {  // OpenCV 4.6's YAML parser lets length_error out on some text
    input_error(file.string() + ": not " + what + " (" + e.what() + ")");
  }
  if (!in.isOpened()) input_error(file.string() + ": cannot read");
  return in;
}

void read_intrinsics_file(const std::filesystem::path& file, Camera& cam, const std::string& which, double* rms) {
  const cv::FileStorage in = open_opencv_file(file, "an OpenCV YAML/XML file");
  const bool stereo = which == "1" || which == "2";
  const cv::Mat K = read_matrix(in, file, stereo ? "M" + which : "camera_matrix");
  if (K.rows != 3 || K.cols != 3 || !(K.at<double>(0, 0) > 0) || !(K.at<double>(1, 1) > 0))
    input_error(file.string() + ": the camera matrix is not a 3x3 K with positive focal lengths");
  const cv::Mat d = read_matrix(in, file, stereo ? "D" + which : "distortion_coefficients").reshape(1, 1);
  const int n = d.cols;
  if (n != 4 && n != 5 && n != 8 && n != 12)
    input_error(file.string() + ": " + std::to_string(n) + " distortion coefficients (expected 4, 5, 8 or 12)");
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) cam.K(r, c) = K.at<double>(r, c);
  cam.distortion.assign(d.begin<double>(), d.end<double>());
  int w = 0, h = 0;
  in["image_width"] >> w;
  in["image_height"] >> h;
  if (rms) {
    *rms = 0;
    in["avg_reprojection_error"] >> *rms;
  }
  if (w > 0 && h > 0) {
    cam.width = w;
    cam.height = h;
  }
}

}  // namespace tt::capture

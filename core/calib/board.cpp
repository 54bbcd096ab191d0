#include "core/calib/board.hpp"

#include <algorithm>
#include <map>

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/util/error.hpp"

namespace tt::calib {

namespace {

cv::Ptr<cv::aruco::Dictionary> dictionary(const std::string& name) {
  static const std::map<std::string, cv::aruco::PREDEFINED_DICTIONARY_NAME> names = {
      {"4x4_50", cv::aruco::DICT_4X4_50},     {"4x4_100", cv::aruco::DICT_4X4_100},
      {"4x4_250", cv::aruco::DICT_4X4_250},   {"4x4_1000", cv::aruco::DICT_4X4_1000},
      {"5x5_50", cv::aruco::DICT_5X5_50},     {"5x5_100", cv::aruco::DICT_5X5_100},
      {"5x5_250", cv::aruco::DICT_5X5_250},   {"5x5_1000", cv::aruco::DICT_5X5_1000},
      {"6x6_50", cv::aruco::DICT_6X6_50},     {"6x6_100", cv::aruco::DICT_6X6_100},
      {"6x6_250", cv::aruco::DICT_6X6_250},   {"6x6_1000", cv::aruco::DICT_6X6_1000},
      {"7x7_50", cv::aruco::DICT_7X7_50},     {"7x7_1000", cv::aruco::DICT_7X7_1000},
      {"original", cv::aruco::DICT_ARUCO_ORIGINAL}};
  std::string key = name;
  std::transform(key.begin(), key.end(), key.begin(), [](unsigned char c) { return std::tolower(c); });
  if (key.rfind("dict_", 0) == 0) key = key.substr(5);
  const auto it = names.find(key);
  if (it == names.end()) input_error("unknown ArUco dictionary \"" + name + "\" (e.g. 4x4_50, 5x5_100, 6x6_250)");
  return cv::aruco::getPredefinedDictionary(it->second);
}

cv::Ptr<cv::aruco::CharucoBoard> charuco(const BoardSpec& s) {
  const double marker = s.marker_m > 0 ? s.marker_m : 0.75 * s.square_m;
  if (marker >= s.square_m) input_error("ChArUco marker side must be smaller than the square");
  return cv::aruco::CharucoBoard::create(s.size.width, s.size.height, static_cast<float>(s.square_m),
                                         static_cast<float>(marker), dictionary(s.dictionary));
}

cv::Mat grey_of(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat g;
  cv::cvtColor(image, g, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return g;
}

// The detectors list the corners from either end of the board (the two differ, and either may
// turn between views). A board of odd x even inner corners has a dark and a light corner square:
// the corners are put in the order that starts at the corner whose square is dark, so that every
// view of the board gives it the same pose. (Boards of even x even or odd x odd corners look the
// same turned half round; their order stays as detected.)
void canonical_order(const cv::Mat& grey, cv::Size size, std::vector<cv::Point2f>& c) {
  const int w = size.width;
  if ((size.width + size.height) % 2 == 0 || size.width < 3 || static_cast<int>(c.size()) != size.area()) return;
  const cv::Point2f e1 = c[1] - c[0], e2 = c[static_cast<size_t>(w)] - c[0];
  const auto mean_at = [&](cv::Point2f p) {
    cv::Mat patch;
    cv::getRectSubPix(grey, cv::Size(3, 3), p, patch, CV_32F);
    return cv::mean(patch)[0];
  };
  // The square diagonally inside corner 0 has the corner square's colour; the next one along the
  // row has the other.
  const double same = mean_at(c[0] + 0.5f * (e1 + e2)), other = mean_at(c[0] + 1.5f * e1 + 0.5f * e2);
  if (same > other) std::reverse(c.begin(), c.end());
}

std::optional<BoardView> detect_chessboard(const cv::Mat& grey, const BoardSpec& spec, std::string* why) {
  std::vector<cv::Point2f> corners;
  // A plain threshold finds a well-lit board in a few milliseconds; where it fails (oblique
  // views) the sector-based detector takes about 0.1 s. Adaptive thresholds took 0.25 s on a
  // found board and up to 36 s on an oblique view they did not find; stream selection by table
  // angle reads every frame.
  if (!cv::findChessboardCorners(grey, spec.size, corners, 0) && !cv::findChessboardCornersSB(grey, spec.size, corners, 0)) {
    if (why) *why = "no " + std::to_string(spec.size.width) + "x" + std::to_string(spec.size.height) + " chessboard found";
    return std::nullopt;
  }
  cv::cornerSubPix(grey, corners, cv::Size(11, 11), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01));
  canonical_order(grey, spec.size, corners);
  BoardView v;
  v.image_size = grey.size();
  v.image = std::move(corners);
  v.object = spec.corners();
  for (int i = 0; i < static_cast<int>(v.image.size()); ++i) v.ids.push_back(i);
  return v;
}

std::optional<BoardView> detect_charuco(const cv::Mat& grey, const BoardSpec& spec, std::string* why) {
  const auto board = charuco(spec);
  std::vector<std::vector<cv::Point2f>> markers;
  std::vector<int> ids;
  cv::aruco::detectMarkers(grey, board->dictionary, markers, ids);
  std::vector<cv::Point2f> corners;
  std::vector<int> corner_ids;
  if (!ids.empty()) cv::aruco::interpolateCornersCharuco(markers, ids, grey, board, corners, corner_ids);
  constexpr int kMinCorners = 6;
  if (static_cast<int>(corners.size()) < kMinCorners) {
    if (why)
      *why = ids.empty() ? "no ArUco marker found"
                         : "only " + std::to_string(corners.size()) + " of " + std::to_string(spec.corner_count()) +
                               " ChArUco corners found (at least " + std::to_string(kMinCorners) + " needed)";
    return std::nullopt;
  }
  BoardView v;
  v.image_size = grey.size();
  v.image = std::move(corners);
  for (int id : corner_ids) v.object.push_back(board->chessboardCorners[static_cast<size_t>(id)]);
  v.ids = std::move(corner_ids);
  return v;
}

}  // namespace

int BoardSpec::corner_count() const {
  return kind == Kind::kChessboard ? size.area() : (size.width - 1) * (size.height - 1);
}

std::vector<cv::Point3f> BoardSpec::corners() const {
  if (kind == Kind::kCharuco) return charuco(*this)->chessboardCorners;
  std::vector<cv::Point3f> p;
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      p.emplace_back(static_cast<float>(x * square_m), static_cast<float>(y * square_m), 0.f);
  return p;
}

cv::Size parse_board_size(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w < 2 || h < 2)
    input_error("board size \"" + text + "\": expected COLSxROWS, e.g. 9x6");
  return {w, h};
}

std::optional<BoardView> detect_board(const cv::Mat& image, const BoardSpec& spec, std::string* why) {
  if (image.empty()) {
    if (why) *why = "empty image";
    return std::nullopt;
  }
  const cv::Mat grey = grey_of(image);
  return spec.kind == BoardSpec::Kind::kChessboard ? detect_chessboard(grey, spec, why) : detect_charuco(grey, spec, why);
}

cv::Mat draw_board(const BoardSpec& spec, int px) {
  const int cols = spec.kind == BoardSpec::Kind::kChessboard ? spec.size.width + 1 : spec.size.width;
  const int rows = spec.kind == BoardSpec::Kind::kChessboard ? spec.size.height + 1 : spec.size.height;
  cv::Mat img(cv::Size((cols + 2) * px, (rows + 2) * px), CV_8UC1, cv::Scalar(255));
  if (spec.kind == BoardSpec::Kind::kCharuco) {
    cv::Mat inner;
    charuco(spec)->draw(cv::Size(cols * px, rows * px), inner, 0, 1);
    inner.copyTo(img(cv::Rect(px, px, cols * px, rows * px)));
    return img;
  }
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x)
      if ((x + y) % 2 == 0) img(cv::Rect((x + 1) * px, (y + 1) * px, px, px)).setTo(0);
  return img;
}

}  // namespace tt::calib

#pragma once
// Calibration boards (paper Sec. 4: the cameras are calibrated in advance from a pattern) and
// their detection in one image: a chessboard (OpenCV's inner-corner count, corners refined to
// sub-pixel precision) or a ChArUco board (squares with ArUco markers; partial views count).
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace tt::calib {

struct BoardSpec {
  enum class Kind { kChessboard, kCharuco };
  Kind kind = Kind::kChessboard;
  /// Chessboard: inner corners across x down; ChArUco: squares across x down.
  cv::Size size{9, 6};
  double square_m = 0.025;
  double marker_m = 0;                 // ChArUco marker side (default 0.75 of the square)
  std::string dictionary = "4x4_50";   // ChArUco: ArUco dictionary, as in DICT_4X4_50

  /// Corners a full view shows: the chessboard's inner corners, ChArUco's inner corners.
  int corner_count() const;
  /// Every corner of the board in its own frame (z = 0, metres), in detection order / by id.
  std::vector<cv::Point3f> corners() const;
};

/// "9x6" -> cv::Size(9, 6); InputError naming the text otherwise.
cv::Size parse_board_size(const std::string& text);

/// One image's board corners: pixels and the matching board points.
struct BoardView {
  std::string name;
  cv::Size image_size;
  std::vector<cv::Point2f> image;
  std::vector<cv::Point3f> object;
  std::vector<int> ids;  // which board corner each is (chessboard: its index in corners())
};

/// The board's corners in a grey or colour image, or nullopt with the reason in *why ("board
/// not found", "only 7 of 40 corners"). ChArUco views need at least 6 corners; a chessboard
/// view needs all of them.
std::optional<BoardView> detect_board(const cv::Mat& image, const BoardSpec& spec, std::string* why = nullptr);

/// An image of the board for printing or for synthetic views: `px_per_square` pixels a square,
/// a white margin of one square.
cv::Mat draw_board(const BoardSpec& spec, int px_per_square);

}  // namespace tt::calib

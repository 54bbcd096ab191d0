#pragma once
// The calibration board's command-line options, shared by `calibrate` and `import` (whose
// selection by table angle reads a board in a stream).
#include <string>

#include <CLI/CLI.hpp>

#include "core/calib/board.hpp"
#include "core/util/error.hpp"

namespace tt::app {

struct BoardArgs {
  std::string size = "9x6", dictionary = "4x4_50";
  double square = 0.025, marker = 0;
  bool charuco = false;

  tt::calib::BoardSpec spec() const {
    tt::calib::BoardSpec b;
    b.kind = charuco ? tt::calib::BoardSpec::Kind::kCharuco : tt::calib::BoardSpec::Kind::kChessboard;
    b.size = tt::calib::parse_board_size(size);
    if (!(square > 0)) tt::input_error("--square must be positive (metres)");
    b.square_m = square;
    b.marker_m = marker;
    b.dictionary = dictionary;
    return b;
  }
};

inline void add_board_options(CLI::App& app, BoardArgs& b) {
  app.add_option("--board", b.size, "Chessboard inner corners, or ChArUco squares, COLSxROWS")->capture_default_str();
  app.add_option("--square", b.square, "Square side in metres")->capture_default_str();
  app.add_flag("--charuco", b.charuco, "The board is a ChArUco board (--board counts its squares)");
  app.add_option("--marker", b.marker, "ChArUco marker side in metres (default 0.75 of the square)");
  app.add_option("--dictionary", b.dictionary, "ChArUco ArUco dictionary")->capture_default_str();
}

}  // namespace tt::app

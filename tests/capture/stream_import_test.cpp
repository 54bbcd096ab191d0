// Frame selection of image streams: by count (spread evenly), by step and by time, and the
// errors naming the stream when the selection cannot give the rig's poses.
#include <gtest/gtest.h>

#include "core/capture/stream_import.hpp"
#include "core/util/error.hpp"

using tt::capture::FrameSelection;
using tt::capture::select_frames;

TEST(StreamSelection, ByCountStepAndTime) {
  FrameSelection sel;
  EXPECT_EQ(select_frames(sel, 10, 25, 5, "s"), (std::vector<int>{0, 2, 4, 6, 8}));
  sel.first = 1;
  EXPECT_EQ(select_frames(sel, 10, 25, 3, "s"), (std::vector<int>{1, 4, 7}));
  sel = {};
  sel.every = 3;
  EXPECT_EQ(select_frames(sel, 10, 25, 0, "s"), (std::vector<int>{0, 3, 6, 9}));
  EXPECT_EQ(select_frames(sel, 10, 25, 2, "s"), (std::vector<int>{0, 3}));  // the rig's count
  sel = {};
  sel.every_s = 0.5;  // 12.5 frames at 25 fps
  EXPECT_EQ(select_frames(sel, 60, 25, 0, "s"), (std::vector<int>{0, 13, 25, 38, 50}));
}

TEST(StreamSelection, ErrorsNameTheStream) {
  const auto error_of = [](FrameSelection sel, int frames, double fps, int wanted) {
    try {
      select_frames(sel, frames, fps, wanted, "left.mp4");
    } catch (const tt::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error_of({}, 10, 25, 30), "left.mp4: 30 frames wanted, the stream holds 10 (the rig has 30 turntable poses)");
  FrameSelection every;
  every.every = 4;
  EXPECT_EQ(error_of(every, 10, 25, 30), "left.mp4: the selection keeps 3 frames, the rig has 30 turntable poses");
  FrameSelection timed;
  timed.every_s = 1;
  EXPECT_EQ(error_of(timed, 10, 0, 0), "left.mp4: --every-s needs a video with a frame rate");
  FrameSelection late;
  late.first = 12;
  EXPECT_EQ(error_of(late, 10, 25, 0), "left.mp4: the first frame 12 is outside the stream's 10");
}

#pragma once
// Image streams into a capture folder (issue "Real rigs", item 5): one video file or folder of
// numbered photos per camera of a rig, and one image per turntable step kept from each. The rig
// is a capture folder without images: its capture.json gives the cameras (K, distortion or an
// intrinsics file, world_to_camera, roles) and, unless a constant step is given, the table
// pose of every frame (`turntable calibrate turntable` writes them).
#include <filesystem>
#include <string>
#include <vector>

#include "core/capture/capture.hpp"
#include "core/util/job.hpp"

namespace tt::capture {

struct StreamSource {
  std::string camera;   // a camera of the rig
  fs::path path;        // a video file, or a folder of photos (in sorted name order)
  int offset = 0;       // this stream's frame k is the first camera's frame k - offset
};

/// Which stream frames become capture frames: evenly spaced over the first camera's stream
/// (by count, the default), every `every`-th frame, one every `every_s` seconds of video, or the
/// frames given (by the table's angle, core/calib/table_angles.hpp); counted from `first`. The
/// same stream indices (shifted by each source's offset) are taken from every camera.
struct FrameSelection {
  int first = 0;
  int every = 0;        // > 0: by step in stream frames
  double every_s = 0;   // > 0: by time (videos only)
  int count = 0;        // frames to keep (0: the rig's frame count, else as many as there are)
  std::vector<int> frames;  // given: exactly these stream frames of the first source
};

struct StreamImportOptions {
  std::vector<StreamSource> sources;
  FrameSelection selection;
  double step_deg = 0;  // != 0: frame t is the table turned t * step_deg about z (the rig's frames ignored)
  std::vector<double> angles_deg;  // given: frame t is the table turned angles_deg[t] about z (measured)
};

struct StreamImportReport {
  int frames = 0;
  std::vector<int> stream_frames;  // per source: the frames its stream holds
  std::vector<int> first_index;    // per source: the stream frame that became frame 0
  std::vector<std::string> notes;
};

/// A stream's frame count and its frames by index (InputError naming the file, and the frame
/// where one cannot be read).
class ImageStream {
 public:
  explicit ImageStream(const fs::path& path);
  ~ImageStream();
  ImageStream(const ImageStream&) = delete;
  ImageStream& operator=(const ImageStream&) = delete;
  bool is_video() const { return photos_.empty(); }
  int frame_count() const { return count_; }
  double fps() const { return fps_; }
  /// Frame `k` (CV_8UC3). Videos are read forwards; asking for an earlier frame reopens it.
  cv::Mat frame(int k);

 private:
  struct Video;
  fs::path path_;
  std::vector<fs::path> photos_;
  std::unique_ptr<Video> video_;
  int count_ = 0;
  double fps_ = 0;
};

/// The stream indices (of the first source) that the selection keeps; InputError naming
/// `stream` when it keeps fewer than `wanted` (> 0) or none.
std::vector<int> select_frames(const FrameSelection& sel, int stream_frames, double fps, int wanted, const std::string& stream);

/// The rig's cameras and poses: capture.json in the folder `rig`, or `rig` itself.
Capture read_rig(const fs::path& rig);

/// Reads the rig, takes the selected frames from every stream and writes a capture folder at
/// `out` (into a sibling `.partial` folder first, renamed at the end: nothing is left at `out`
/// on error). InputError naming the file, camera and frame for every mismatch: a camera the rig
/// lacks or without a stream, a stream that cannot be opened or is too short, an image of
/// another size than its camera's, a frame count unlike the rig's.
StreamImportReport import_streams(const fs::path& rig, const StreamImportOptions& opt, const fs::path& out,
                                  const JobContext& ctx = {});
/// The same with the rig given (its root is not read).
StreamImportReport import_streams(const Capture& rig, const StreamImportOptions& opt, const fs::path& out,
                                  const JobContext& ctx = {});

}  // namespace tt::capture

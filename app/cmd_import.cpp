// turntable import: a published multi-view set (projection matrices, Middlebury par files or
// OpenCV YAML/XML, and their images), or a rig's image streams (a video or photo folder per
// camera), into a capture folder.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>

#include <nlohmann/json.hpp>

#include "app/board_args.hpp"
#include "app/command.hpp"
#include "core/calib/import_views.hpp"
#include "core/calib/opencv_views.hpp"
#include "core/calib/table_angles.hpp"
#include "core/capture/stream_import.hpp"
#include "core/util/error.hpp"

namespace {

struct ImportArgs {
  std::string pmatrices, middlebury, opencv, images, out, rig;
  std::vector<std::string> videos, photos, offsets;
  tt::capture::FrameSelection selection;
  double step_deg = 0, every_deg = 0;
  std::string angle_camera;
  bool sync_by_table = false;
  tt::app::BoardArgs board;
  bool json = false, quiet = false;
};

/// "NAME=VALUE" split at the first '='; InputError naming the option otherwise.
std::pair<std::string, std::string> named(const std::string& s, const char* option) {
  const auto eq = s.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == s.size())
    tt::input_error(std::string("import: ") + option + " \"" + s + "\": expected CAMERA=VALUE");
  return {s.substr(0, eq), s.substr(eq + 1)};
}

std::vector<tt::capture::StreamSource> sources_of(const ImportArgs& a) {
  std::map<std::string, int> offset;
  for (const auto& o : a.offsets) {
    const auto [cam, v] = named(o, "--offset");
    char* end = nullptr;
    const long k = std::strtol(v.c_str(), &end, 10);
    if (*end || k < -1000000 || k > 1000000) tt::input_error("import: --offset " + o + ": expected CAMERA=FRAMES (an integer)");
    offset[cam] = static_cast<int>(k);
  }
  std::vector<tt::capture::StreamSource> s;
  for (const auto& v : a.videos) {
    const auto [cam, file] = named(v, "--video");
    s.push_back({cam, file, 0});
  }
  for (const auto& p : a.photos) {
    const auto [cam, dir] = named(p, "--photos");
    s.push_back({cam, dir, 0});
  }
  for (auto& x : s)
    if (offset.count(x.camera)) x.offset = offset[x.camera];
  for (const auto& [cam, k] : offset) {
    bool found = false;
    for (const auto& x : s) found = found || x.camera == cam;
    if (!found) tt::input_error("import: --offset " + cam + "=" + std::to_string(k) + ": no stream for camera " + cam);
  }
  return s;
}

int run_streams(const ImportArgs& a) {
  tt::capture::StreamImportOptions opt;
  opt.sources = sources_of(a);
  opt.selection = a.selection;
  opt.step_deg = a.step_deg;
  const auto job = tt::app::cli_job(a.quiet);
  std::vector<std::string> notes;
  if (a.sync_by_table || a.every_deg != 0) {
    if (!a.offsets.empty() && a.sync_by_table) tt::input_error("import: --sync-by-table finds the offsets; give it or --offset, not both");
    notes = tt::calib::apply_table_angles(tt::capture::read_rig(a.rig), a.board.spec(), {a.sync_by_table, a.every_deg, a.angle_camera},
                                          opt, job);
  }
  auto rep = tt::capture::import_streams(a.rig, opt, a.out, job);
  rep.notes.insert(rep.notes.begin(), notes.begin(), notes.end());
  tt::app::end_progress();
  if (a.json) {
    std::cout << nlohmann::json{{"out", a.out}, {"frames", rep.frames}, {"stream_frames", rep.stream_frames},
                                {"first_index", rep.first_index}, {"table_angles_deg", opt.angles_deg}, {"notes", rep.notes}}
                     .dump(2)
              << "\n";
    return 0;
  }
  for (const auto& n : rep.notes) std::printf("%s\n", n.c_str());
  std::printf("%d frames x %zu cameras -> %s\n", rep.frames, opt.sources.size(), a.out.c_str());
  return 0;
}

int run_views(const ImportArgs& a) {
  if (a.images.empty()) tt::input_error("import: give --images DIR with the views' images");
  const auto views = [&] {
    if (!a.pmatrices.empty()) return tt::calib::read_projection_matrices(a.pmatrices);
    if (!a.middlebury.empty()) return tt::calib::read_middlebury_par(a.middlebury);
    return tt::calib::read_opencv_views(a.opencv);
  }();
  const auto rep = tt::calib::import_views(views, a.images, a.out);
  for (const auto& n : rep.notes) std::fprintf(stderr, "note: %s\n", n.c_str());
  if (a.json) {
    std::cout << nlohmann::json{{"out", a.out},   {"views", views.size()},   {"one_camera", rep.one_camera},
                                {"ring", rep.ring}, {"mirrored", rep.mirrored}, {"notes", rep.notes}}
                     .dump(2)
              << "\n";
  } else {
    std::printf("%zu views -> %s (%s%s)\n", views.size(), a.out.c_str(),
                rep.one_camera ? "one camera, a frame per view" : "a camera per view",
                rep.ring ? "; the ring's axis is the table's z" : "");
  }
  return 0;
}

void add_view_options(CLI::App& sub, ImportArgs& a) {
  auto* pm = sub.add_option("--pmatrices", a.pmatrices, "Text file: a line naming each view, then the 3 rows of its P")
                 ->check(CLI::ExistingFile);
  auto* mb = sub.add_option("--middlebury", a.middlebury, "Middlebury *_par.txt (name k11..k33 r11..r33 t1 t2 t3)")
                 ->check(CLI::ExistingFile);
  auto* ocv = sub.add_option("--opencv", a.opencv,
                             "OpenCV YAML/XML: a sequence \"views\" of {name, camera_matrix, R (or rvec), T, "
                             "distortion_coefficients} or {name, P}")
                  ->check(CLI::ExistingFile);
  pm->excludes(mb);
  ocv->excludes(pm)->excludes(mb);
  sub.add_option("--images", a.images, "Folder of the views' images (by name, else in sorted order)")->check(CLI::ExistingDirectory);
}

void add_stream_options(CLI::App& sub, ImportArgs& a) {
  sub.add_option("--rig", a.rig, "Streams: a capture folder without images (capture.json: the cameras and the table's poses)");
  sub.add_option("--video", a.videos, "Streams: CAMERA=FILE, a video of that camera (repeat per camera)");
  sub.add_option("--photos", a.photos, "Streams: CAMERA=DIR, a folder of that camera's numbered photos");
  sub.add_option("--offset", a.offsets, "Streams: CAMERA=K, that stream's frame k is the first camera's frame k - K");
  sub.add_option("--first", a.selection.first, "Streams: the first camera's first frame to keep")->check(CLI::NonNegativeNumber);
  auto* every = sub.add_option("--every", a.selection.every, "Streams: keep every K-th frame")->check(CLI::PositiveNumber);
  auto* every_s = sub.add_option("--every-s", a.selection.every_s, "Streams: keep one frame every S seconds of video")
                      ->check(CLI::PositiveNumber);
  every->excludes(every_s);
  sub.add_option("--frames", a.selection.count,
                 "Streams: frames to keep (default: the rig's poses, spread evenly over the stream unless --every or --every-s)")
      ->check(CLI::PositiveNumber);
  sub.add_option("--step-deg", a.step_deg, "Streams: the table turns this much per kept frame (instead of the rig's poses)");
  sub.add_option("--every-deg", a.every_deg,
                 "Streams: keep a frame each time the table has turned this much more, as a board on the table shows it in "
                 "the angle camera's stream (--board, --square...); the measured angles replace the rig's poses")
      ->check(CLI::Range(0.1, 180.0));
  sub.add_option("--angle-camera", a.angle_camera, "Streams: the camera whose stream shows the board (default: the rig's first)");
  sub.add_flag("--sync-by-table", a.sync_by_table,
               "Streams: find each stream's offset against the first camera's where the table angles that the board shows "
               "in both match (instead of --offset)");
  tt::app::add_board_options(sub, a.board);
}

tt::app::Registrar reg(
    "import",
    "Make a capture folder from a multi-view set (projection matrices, Middlebury par files or OpenCV YAML/XML) "
    "or from a rig's videos or photo folders",
    [](CLI::App& sub) -> tt::app::RunFn {
      auto a = std::make_shared<ImportArgs>();
      add_view_options(sub, *a);
      add_stream_options(sub, *a);
      sub.add_option("--out", a->out, "Capture folder to write")->required();
      sub.add_flag("--json", a->json, "Print the report as JSON");
      sub.add_flag("-q,--quiet", a->quiet, "No progress output");
      return [a]() -> int {
        const bool views = !a->pmatrices.empty() || !a->middlebury.empty() || !a->opencv.empty();
        const bool streams = !a->rig.empty() || !a->videos.empty() || !a->photos.empty();
        if (views && streams) tt::input_error("import: a multi-view set or a rig's streams, not both");
        if (views) return run_views(*a);
        if (!streams)
          tt::input_error("import: give --pmatrices, --middlebury or --opencv FILE with --images DIR, or --rig RIG with "
                          "--video/--photos CAMERA=...");
        if (a->rig.empty()) tt::input_error("import: the streams need --rig RIG (capture.json with the cameras and poses)");
        return run_streams(*a);
      };
    });

}  // namespace

// turntable calibrate intrinsics|stereo: cameras from pictures of a calibration board.
#include <cstdio>
#include <iostream>
#include <optional>

#include <nlohmann/json.hpp>

#include "app/board_args.hpp"
#include "app/command.hpp"
#include "core/calib/calibrate.hpp"
#include "core/calib/rig.hpp"
#include "core/calib/turntable.hpp"
#include "core/util/file_io.hpp"
#include "core/util/error.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using tt::app::BoardArgs;
using tt::app::add_board_options;

json matrix_json(const cv::Mat& m) {
  json rows = json::array();
  for (int r = 0; r < m.rows; ++r) {
    json row = json::array();
    for (int c = 0; c < m.cols; ++c) row.push_back(m.at<double>(r, c));
    rows.push_back(row);
  }
  return rows;
}

json views_json(const std::vector<tt::calib::ViewReport>& views) {
  json a = json::array();
  for (const auto& v : views) {
    json j = {{"image", v.name}, {"used", v.used}};
    if (v.used) j.update({{"corners", v.corners}, {"rms_px", v.rms_px}});
    else j["skipped"] = v.why;
    a.push_back(j);
  }
  return a;
}

json intrinsics_json(const tt::calib::Intrinsics& c) {
  return {{"width", c.size.width}, {"height", c.size.height}, {"K", matrix_json(c.K)},
          {"distortion", matrix_json(c.dist)[0]}, {"rms_px", c.rms}};
}

void print_skipped(const std::vector<tt::calib::ViewReport>& views) {
  for (const auto& v : views)
    if (!v.used) std::fprintf(stderr, "skipped %s: %s\n", v.name.c_str(), v.why.c_str());
}

struct IntrinsicsArgs {
  std::vector<std::string> images;
  std::string out;
  BoardArgs board;
  tt::calib::IntrinsicsOptions opt;
  bool json = false, quiet = false;
};

int run_intrinsics(const IntrinsicsArgs& a) {
  std::vector<fs::path> files(a.images.begin(), a.images.end());
  const auto job = tt::app::cli_job(a.quiet);
  const auto r = tt::calib::calibrate_intrinsics(files, a.board.spec(), a.opt, job);
  tt::app::end_progress();
  tt::calib::write_intrinsics(a.out, r.camera);
  print_skipped(r.views);
  const auto& K = r.camera.K;
  if (a.json) {
    json j = intrinsics_json(r.camera);
    j.update({{"out", a.out}, {"views", views_json(r.views)}});
    std::cout << j.dump(2) << "\n";
  } else {
    int used = 0;
    for (const auto& v : r.views) used += v.used;
    std::printf("%d of %zu views used; RMS reprojection error %.3f px\n", used, r.views.size(), r.camera.rms);
    std::printf("fx %.2f  fy %.2f  cx %.2f  cy %.2f\n", K.at<double>(0, 0), K.at<double>(1, 1), K.at<double>(0, 2),
                K.at<double>(1, 2));
    std::printf("wrote %s\n", a.out.c_str());
  }
  return 0;
}

struct StereoArgs {
  std::string pairs, left_intr, right_intr, out;
  std::vector<std::string> left, right;
  BoardArgs board;
  bool json = false, quiet = false;
};

int run_stereo(const StereoArgs& a) {
  std::vector<fs::path> left(a.left.begin(), a.left.end()), right(a.right.begin(), a.right.end());
  if (!a.pairs.empty()) tt::calib::read_pair_list(a.pairs, left, right);
  if (left.empty()) tt::input_error("calibrate stereo: give --pairs LIST or --left IMAGES... --right IMAGES...");
  std::optional<tt::calib::Intrinsics> li, ri;
  if (!a.left_intr.empty()) li = tt::calib::read_intrinsics(a.left_intr);
  if (!a.right_intr.empty()) ri = tt::calib::read_intrinsics(a.right_intr);
  const auto job = tt::app::cli_job(a.quiet);
  const auto r = tt::calib::calibrate_stereo(left, right, a.board.spec(), li ? &*li : nullptr, ri ? &*ri : nullptr, job);
  tt::app::end_progress();
  tt::calib::write_stereo(a.out, r);
  print_skipped(r.pairs);
  if (a.json) {
    std::cout << json{{"left", intrinsics_json(r.left)}, {"right", intrinsics_json(r.right)}, {"R", matrix_json(r.R)},
                      {"T", matrix_json(r.T.reshape(1, 1))[0]}, {"baseline_m", r.baseline_m}, {"rms_px", r.rms},
                      {"out", a.out}, {"pairs", views_json(r.pairs)}}
                     .dump(2)
              << "\n";
  } else {
    int used = 0;
    for (const auto& v : r.pairs) used += v.used;
    std::printf("%d of %zu pairs used; RMS reprojection error %.3f px; baseline %.4f m\n", used, r.pairs.size(), r.rms,
                r.baseline_m);
    std::printf("wrote %s\n", a.out.c_str());
  }
  return 0;
}

struct TurntableArgs {
  std::vector<std::string> images;
  std::string intrinsics, out;
  BoardArgs board;
  tt::calib::TurntableOptions opt;
  bool json = false, quiet = false;
};

int run_turntable(const TurntableArgs& a) {
  std::vector<fs::path> files(a.images.begin(), a.images.end());
  const auto cam = tt::calib::read_intrinsics(a.intrinsics);
  const auto job = tt::app::cli_job(a.quiet);
  const auto r = tt::calib::calibrate_turntable(files, a.board.spec(), cam, a.opt, job);
  tt::app::end_progress();
  const json j = tt::calib::turntable_json(r);
  tt::write_json_atomic(a.out, j);
  // A board that slid on the table, or pictures that are not of one turn, do not fit one axis.
  constexpr double kPoorFitPx = 2.0;
  for (size_t t = 0; t < r.frames.size(); ++t)
    if (r.frames[t].model_rms_px > kPoorFitPx)
      std::fprintf(stderr, "warning: frame %zu (%s) is %.1f px off the fitted table motion: did the board move on the table?\n",
                   t, r.frames[t].image.c_str(), r.frames[t].model_rms_px);
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  double worst = 0;
  for (const auto& f : r.frames) worst = std::max(worst, f.model_rms_px);
  std::printf("%zu frames; mean step %.3f deg; axis %.3f deg from the board's normal; worst frame %.3f px\n",
              r.frames.size(), r.step_deg, r.tilt_deg, worst);
  for (size_t t = 0; t < r.frames.size(); ++t)
    std::printf("  frame %zu: %8.3f deg  (board pose %.3f px, through the table motion %.3f px)\n", t,
                r.frames[t].angle_deg, r.frames[t].pnp_rms_px, r.frames[t].model_rms_px);
  std::printf("wrote %s (world_to_camera of this camera, and capture.json's frames)\n", a.out.c_str());
  return 0;
}


struct RigArgs {
  std::vector<std::string> cameras, stereo, holdout;
  std::string turntable, out;
  bool json = false;
};

/// "NAME=PATH" split at the first '='.
std::pair<std::string, std::string> named_path(const std::string& s, const char* option) {
  const auto eq = s.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == s.size())
    tt::input_error(std::string("calibrate rig: ") + option + " \"" + s + "\": expected CAMERA=FILE");
  return {s.substr(0, eq), s.substr(eq + 1)};
}

int run_rig(const RigArgs& a) {
  std::vector<tt::calib::RigCamera> cams;
  for (const auto& c : a.cameras) {
    const auto [name, file] = named_path(c, "--camera");
    tt::calib::RigCamera rc;
    rc.name = name;
    rc.intrinsics = tt::calib::read_intrinsics(file);
    for (const auto& h : a.holdout)
      if (h == name) rc.role = tt::capture::CameraRole::kHoldout;
    cams.push_back(rc);
  }
  if (cams.empty()) tt::input_error("calibrate rig: give --camera NAME=INTRINSICS.yml for every camera (the turntable's first)");
  for (const auto& s : a.stereo) {
    const auto [name, file] = named_path(s, "--stereo");
    size_t i = 1;
    while (i < cams.size() && cams[i].name != name) ++i;
    if (i == cams.size()) tt::input_error("calibrate rig: --stereo " + s + ": no other --camera " + name);
    cams[i].from_table_camera = tt::calib::read_stereo_pose(file);
  }
  for (size_t i = 1; i < cams.size(); ++i)
    if (cams[i].from_table_camera.isIdentity())
      tt::input_error("calibrate rig: camera " + cams[i].name + " has no pose: --stereo " + cams[i].name + "=STEREO.yml (its pose from " +
                      cams[0].name + "'s)");
  Eigen::Matrix4d w2c;
  std::vector<tt::capture::Frame> frames;
  tt::calib::read_turntable_file(a.turntable, w2c, frames);
  tt::capture::Capture rig = tt::calib::assemble_rig(cams, w2c, frames);
  if (fs::exists(fs::path(a.out) / "capture.json")) tt::input_error(a.out + ": a capture is there already");
  fs::create_directories(a.out);
  rig.root = a.out;
  tt::capture::write_capture_json(rig);
  if (a.json) {
    std::cout << tt::capture::capture_to_json(rig).dump(2) << "\n";
    return 0;
  }
  std::printf("%zu cameras, %zu table poses -> %s (import its streams with turntable import --rig %s)\n", rig.cameras.size(),
              rig.frames.size(), (fs::path(a.out) / "capture.json").c_str(), a.out.c_str());
  return 0;
}

tt::app::Registrar reg(
    "calibrate", "Calibrate cameras and the turntable from pictures of a chessboard or ChArUco board",
    [](CLI::App& sub) -> tt::app::RunFn {
      sub.require_subcommand(1);
      auto ia = std::make_shared<IntrinsicsArgs>();
      CLI::App* in = sub.add_subcommand("intrinsics", "One camera's K and distortion from board pictures");
      in->add_option("images", ia->images, "Pictures of the board from one camera")->required()->check(CLI::ExistingFile);
      in->add_option("--out", ia->out, "Intrinsics file to write (OpenCV YAML)")->required();
      add_board_options(*in, ia->board);
      in->add_flag("--fix-aspect", ia->opt.fix_aspect, "Hold fx = fy");
      in->add_flag("--zero-tangential", ia->opt.zero_tangential, "Hold the tangential distortion at zero");
      in->add_flag("--json", ia->json, "Print the result as JSON");
      in->add_flag("--quiet", ia->quiet, "No progress output");
      auto sa = std::make_shared<StereoArgs>();
      CLI::App* st = sub.add_subcommand("stereo", "Two cameras' fixed relative pose from simultaneous board pictures");
      st->add_option("--pairs", sa->pairs, "OpenCV image list alternating left and right pictures")->check(CLI::ExistingFile);
      st->add_option("--left", sa->left, "Left pictures (in pair order)")->check(CLI::ExistingFile);
      st->add_option("--right", sa->right, "Right pictures (in pair order)")->check(CLI::ExistingFile);
      st->add_option("--left-intrinsics", sa->left_intr, "Left intrinsics file (held fixed; else calibrated here)")
          ->check(CLI::ExistingFile);
      st->add_option("--right-intrinsics", sa->right_intr, "Right intrinsics file (held fixed; else calibrated here)")
          ->check(CLI::ExistingFile);
      st->add_option("--out", sa->out, "Stereo file to write (OpenCV YAML: M1 D1 M2 D2 R T)")->required();
      add_board_options(*st, sa->board);
      st->add_flag("--json", sa->json, "Print the result as JSON");
      st->add_flag("--quiet", sa->quiet, "No progress output");
      auto ta = std::make_shared<TurntableArgs>();
      CLI::App* tb = sub.add_subcommand("turntable", "The turntable's axis and its angle at every frame from a board on the table");
      tb->add_option("images", ta->images, "One picture per frame, in frame order, of a board lying on the table")
          ->required()
          ->check(CLI::ExistingFile);
      tb->add_option("--intrinsics", ta->intrinsics, "The camera's intrinsics file")->required()->check(CLI::ExistingFile);
      tb->add_option("--out", ta->out, "JSON to write: world_to_camera and capture.json's frames")->required();
      add_board_options(*tb, ta->board);
      tb->add_option("--board-thickness", ta->opt.board_thickness_m, "The table top lies this far below the board (metres)")
          ->capture_default_str();
      tb->add_flag("--constant-step", ta->opt.constant_step, "Fit one constant angular step");
      tb->add_flag("--json", ta->json, "Print the result as JSON");
      tb->add_flag("--quiet", ta->quiet, "No progress output");
      auto ra = std::make_shared<RigArgs>();
      CLI::App* rg = sub.add_subcommand("rig", "A rig without images (capture.json) from the cameras' calibrations");
      rg->add_option("--camera", ra->cameras, "NAME=INTRINSICS.yml, every camera; the first is the one the turntable file calibrated")
          ->required();
      rg->add_option("--stereo", ra->stereo, "NAME=STEREO.yml: that camera's pose from the first's (calibrate stereo, first camera as left)");
      rg->add_option("--holdout", ra->holdout, "Cameras that only judge the result (held out of the reconstruction)");
      rg->add_option("--turntable", ra->turntable, "The first camera's turntable calibration (calibrate turntable --out)")
          ->required()
          ->check(CLI::ExistingFile);
      rg->add_option("--out", ra->out, "Rig folder to write (its capture.json)")->required();
      rg->add_flag("--json", ra->json, "Print the rig's capture.json");
      return [ia, sa, ta, ra, in, st, tb, rg]() -> int {
        if (rg->parsed()) return run_rig(*ra);
        if (in->parsed()) return run_intrinsics(*ia);
        if (st->parsed()) return run_stereo(*sa);
        if (tb->parsed()) return run_turntable(*ta);
        return 2;
      };
    });

}  // namespace

// End-to-end tests of bad input (issue 26): a tiny synthetic capture is copied and broken in one
// way, then `turntable check` and `turntable reconstruct` must either stop with exit 2 and one
// line naming the camera or file, or finish with a warning naming the camera (report.json
// `warnings`) and a model that is not silently wrecked.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/util/file_io.hpp"
#include "tests/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using tt::test::CliRun;
CliRun run(const std::string& args) { return tt::test::run_cli(args); }


constexpr int kFrames = 6;

// The tiny capture every test copies: 6 frames of 60 degrees, 240x180, cameras L, R, H.
const fs::path& tiny_capture() {
  static tt::test::TempDir dir;
  static const fs::path cap = [] {
    const fs::path p = dir.path() / "cap";
    const CliRun r = run("synth --out " + p.string() + " --frames 6 --step 60 --size 240x180 --quiet");
    EXPECT_EQ(r.status, 0) << r.out;
    return p;
  }();
  return cap;
}

/// A copy of the tiny capture to break, in its own temporary folder.
struct Broken {
  tt::test::TempDir dir;
  fs::path cap = dir / "cap";
  Broken() { fs::copy(tiny_capture(), cap, fs::copy_options::recursive); }
  fs::path mask(const std::string& camera, int t) const { return cap / "masks" / camera / frame(t); }
  fs::path image(const std::string& camera, int t) const { return cap / "images" / camera / frame(t); }
  static std::string frame(int t) {
    char b[16];
    std::snprintf(b, sizeof b, "%04d.png", t);
    return b;
  }
  /// Every mask of the camera set to one value (255: a failed segmentation; 0: nothing seen).
  void fill_masks(const std::string& camera, int value) const {
    for (int t = 0; t < kFrames; ++t) {
      cv::Mat m = cv::imread(mask(camera, t).string(), cv::IMREAD_GRAYSCALE);
      m.setTo(value);
      ASSERT_TRUE(cv::imwrite(mask(camera, t).string(), m));
    }
  }
};

/// `check` and a quiet `reconstruct` of the broken capture: both must stop at the bad input.
std::vector<std::string> check_and_reconstruct(const Broken& b) {
  return {"check " + b.cap.string(),
          "reconstruct " + b.cap.string() + " --out " + (b.dir / "proj").string() + " --quiet --no-texture"};
}

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

/// The report printed by `reconstruct --json` (progress and warnings come before it).
nlohmann::json report_of(const CliRun& r) {
  const size_t at = r.out.rfind("warning: ") == std::string::npos ? r.out.find('{') : r.out.find("\n{") + 1;
  return nlohmann::json::parse(r.out.substr(at));
}

CliRun reconstruct(const Broken& b, const std::string& extra = "") {
  return run("reconstruct " + b.cap.string() + " --out " + (b.dir / "proj").string() +
             " --iterations 1 --voxel-mm 12 --fit-cycles 1 --no-texture --json --quiet " + extra);
}

bool any_warning_has(const nlohmann::json& rep, const std::string& a, const std::string& b) {
  for (const auto& w : rep.value("warnings", nlohmann::json::array()))
    if (w.get<std::string>().find(a) != std::string::npos && w.get<std::string>().find(b) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(BadInputCli, AllBlackMasksOfOneCameraStopWithTheCameraNamed) {
  Broken b;
  b.fill_masks("L", 0);
  for (const std::string& cmd : check_and_reconstruct(b)) {
    const CliRun r = run(cmd);
    EXPECT_EQ(r.status, 2) << cmd << "\n" << r.out;
    EXPECT_EQ(lines(r.out), 1) << r.out;
    EXPECT_NE(r.out.find("camera L, frames 0-5 (every frame): the silhouette is empty"), std::string::npos) << r.out;
  }
}

TEST(BadInputCli, AMaskOfTheWrongSizeStopsWithTheFileNamed) {
  Broken b;
  ASSERT_TRUE(cv::imwrite(b.mask("R", 2).string(), cv::Mat(90, 120, CV_8UC1, cv::Scalar(0))));
  for (const std::string& cmd : check_and_reconstruct(b)) {
    const CliRun r = run(cmd);
    EXPECT_EQ(r.status, 2) << cmd << "\n" << r.out;
    EXPECT_EQ(lines(r.out), 1) << r.out;
    EXPECT_NE(r.out.find("masks/R/0002.png: mask is 120x90, camera R is 240x180"), std::string::npos) << r.out;
  }
}

TEST(BadInputCli, ATruncatedPngStopsWithOneLineNamingTheFile) {
  for (const bool is_mask : {true, false}) {
    Broken b;
    const fs::path f = is_mask ? b.mask("R", 1) : b.image("L", 3);
    const std::string bytes = tt::read_file(f);
    tt::write_file_atomic(f, std::string_view(bytes).substr(0, bytes.size() / 2));
    for (const std::string& cmd : check_and_reconstruct(b)) {
      const CliRun r = run(cmd);
      EXPECT_EQ(r.status, 2) << cmd << "\n" << r.out;
      EXPECT_EQ(lines(r.out), 1) << r.out;
      EXPECT_NE(r.out.find(f.string() + ": truncated PNG"), std::string::npos) << r.out;
    }
  }
}

TEST(BadInputCli, AnImageHeaderClaimingAHugeSizeIsRejectedBeforeDecoding) {
  Broken b;
  std::string bytes = tt::read_file(b.image("L", 0));
  const unsigned char huge[8] = {0, 0, 0x4e, 0x20, 0, 0, 0x4e, 0x20};  // 20000 x 20000 in the IHDR chunk
  bytes.replace(16, 8, reinterpret_cast<const char*>(huge), 8);
  tt::write_file_atomic(b.image("L", 0), bytes);
  const CliRun r = run("check " + b.cap.string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("images/L/0000.png: image is 20000x20000, camera L is 240x180"), std::string::npos) << r.out;
}

TEST(BadInputCli, TablePosesThatAreNoRingAreAWarning) {
  Broken b;
  nlohmann::json j = tt::read_json(b.cap / "capture.json");
  std::swap(j["frames"][2]["table_to_world"], j["frames"][3]["table_to_world"]);
  tt::write_json_atomic(b.cap / "capture.json", j);
  const CliRun r = run("check " + b.cap.string());
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("warning: turntable, frames 3: the table turns back"), std::string::npos) << r.out;
}

// A failed segmentation of one camera: a warning naming it, the camera left out, and a model
// that still explains the holdout camera (with the white masks carved in, it did not: 0.48).
TEST(BadInputCli, AllWhiteMasksOfOneCameraAreLeftOutWithAWarning) {
  Broken b;
  b.fill_masks("L", 255);
  const CliRun c = run("check " + b.cap.string());
  EXPECT_EQ(c.status, 0) << c.out;
  EXPECT_NE(c.out.find("warning: camera L, frames 0-5 (every frame): the silhouette covers nearly the whole image"),
            std::string::npos) << c.out;
  const CliRun r = reconstruct(b);
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json rep = report_of(r);
  EXPECT_TRUE(any_warning_has(rep, "camera L", "left out of the reconstruction")) << rep["warnings"].dump();
  EXPECT_FALSE(rep["quality_gate"]["camera_mean"].contains("L")) << rep["quality_gate"].dump();
  EXPECT_GT(rep["heldout_jaccard"]["refined"].get<double>(), 0.7) << rep["heldout_jaccard"].dump();
  std::printf("white masks of L: held-out Jaccard %.3f, quality %s\n", rep["heldout_jaccard"]["refined"].get<double>(),
              rep["quality"].get<std::string>().c_str());
}

// The subject cut by the top border of camera L: its images and masks lose their top rows (the
// camera's height and principal point follow), down to a quarter of the subject's height.
TEST(BadInputCli, ASubjectCutByTheTopBorderIsAWarningNamingTheCamera) {
  Broken b;
  const cv::Rect box = cv::boundingRect(cv::imread(b.mask("L", 0).string(), cv::IMREAD_GRAYSCALE));
  const int cut = box.y + box.height / 4;
  std::vector<fs::path> files = {b.cap / "background" / "L.png"};
  for (int t = 0; t < kFrames; ++t) files.insert(files.end(), {b.mask("L", t), b.image("L", t)});
  for (const fs::path& f : files) {
    const cv::Mat m = cv::imread(f.string(), cv::IMREAD_UNCHANGED);
    ASSERT_TRUE(cv::imwrite(f.string(), m.rowRange(cut, m.rows).clone()));
  }
  nlohmann::json j = tt::read_json(b.cap / "capture.json");
  for (auto& cam : j["cameras"])
    if (cam["name"] == "L") {
      cam["height"] = cam["height"].get<int>() - cut;
      cam["K"][1][2] = cam["K"][1][2].get<double>() - cut;
    }
  tt::write_json_atomic(b.cap / "capture.json", j);
  const CliRun c = run("check " + b.cap.string());
  EXPECT_EQ(c.status, 0) << c.out;
  EXPECT_NE(c.out.find("warning: camera L, frames 0-5 (every frame): the silhouette touches the top image border"),
            std::string::npos) << c.out;
  const CliRun r = reconstruct(b);
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json rep = report_of(r);
  EXPECT_TRUE(any_warning_has(rep, "camera L", "touches the top image border")) << rep["warnings"].dump();
  // The head is carved away (held-out about 0.65): the gate calls the model poor.
  EXPECT_EQ(rep["quality"], "poor") << rep["quality_gate"].dump();
  EXPECT_TRUE(any_warning_has(rep, "quality poor", "worst views: camera")) << rep["warnings"].dump();
  std::printf("cut by L's top border: held-out Jaccard %.3f, quality %s, camera means %s, worst views %s\n",
              rep["heldout_jaccard"]["refined"].get<double>(), rep["quality"].get<std::string>().c_str(),
              rep["quality_gate"]["camera_mean"].dump().c_str(), rep["quality_gate"]["worst_views"].dump().c_str());
}

// A full disk, as every writer meets it: the shell caps the size of any file the command writes
// (`ulimit -f`, 512-byte blocks; SIGXFSZ ignored, so a write past the cap fails with EFBIG
// instead of killing the process). Each command must stop with exit 2 and one line naming the
// file, whichever write fails first: no crash, no internal error, no cut file left as a success
// (assimp's OBJ and PLY writers used to ignore their write errors).
TEST(BadInputCli, AFullDiskStopsEveryWriterWithOneLineNamingTheFile) {
  tt::test::TempDir dir;
  const fs::path done = dir / "done";  // a finished project to export from
  const CliRun made = run("reconstruct " + tiny_capture().string() + " --out " + done.string() +
                          " --iterations 1 --voxel-mm 12 --fit-cycles 1 --no-texture --quiet");
  ASSERT_EQ(made.status, 0) << made.out;
  const fs::path cap = dir / "cap", proj = dir / "proj";
  struct Case {
    std::string what, args;
    fs::path out;
  };
  const std::vector<Case> cases = {
      {"synth", "synth --out " + cap.string() + " --frames 6 --step 60 --size 240x180 --quiet", cap},
      {"reconstruct", "reconstruct " + tiny_capture().string() + " --out " + proj.string() +
                          " --iterations 1 --voxel-mm 12 --fit-cycles 1 --no-texture --quiet", proj},
      {"hull", "hull " + tiny_capture().string() + " --out " + (dir / "hull.ply").string() + " --voxel-mm 12", dir / "hull.ply"},
      {"export glb", "export " + done.string() + " --no-texture --quiet --out " + (dir / "m.glb").string(), dir / "m.glb"},
      {"export obj", "export " + done.string() + " --no-texture --quiet --out " + (dir / "m.obj").string(), dir / "m.obj"},
      {"export ply", "export " + done.string() + " --no-texture --quiet --out " + (dir / "m.ply").string(), dir / "m.ply"},
  };
  for (const Case& c : cases) {
    for (int blocks : {2, 1000}) {
      SCOPED_TRACE(c.what + " with files capped at " + std::to_string(blocks * 512) + " bytes");
      const CliRun r = tt::test::run_shell("sh -c \"trap '' XFSZ; ulimit -f " + std::to_string(blocks) + "; " +
                                           std::string(TT_TURNTABLE_EXE) + " " + c.args + "\"");
      EXPECT_EQ(r.status, 2) << r.out;
      EXPECT_NE(r.out.find("is the disk full?"), std::string::npos) << r.out;
      EXPECT_EQ(r.out.find("internal error"), std::string::npos) << r.out;
      if (c.out.has_extension()) {
        EXPECT_FALSE(fs::exists(c.out)) << "a cut file under the final name";
      }
      const size_t e = r.out.rfind("error: ");
      std::printf("%s, files capped at %d bytes: %s", c.what.c_str(), blocks * 512,
                  e == std::string::npos ? "(no error line)\n" : r.out.substr(e).c_str());
      std::error_code ec;
      fs::remove_all(c.out, ec);
    }
  }
}

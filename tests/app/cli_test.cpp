// End-to-end tests of the command line: exit status, one-line errors, JSON output, the pipeline.
#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/pipeline/project.hpp"
#include "tests/export/validator.hpp"
#include "tests/test_support.hpp"

namespace {

using tt::test::CliRun;
CliRun run(const std::string& args) { return tt::test::run_cli(args); }

// One small synthetic capture shared by the tests of this file (built once).
const tt::test::fs::path& small_capture() {
  static tt::test::TempDir dir;
  static const tt::test::fs::path cap = [] {
    const auto p = dir.path() / "cap";
    const CliRun r = run("synth --out " + p.string() + " --frames 8 --step 45 --size 320x240 --quiet");
    EXPECT_EQ(r.status, 0) << r.out;
    return p;
  }();
  return cap;
}

}  // namespace

TEST(Cli, HelpForEverySubcommand) {
  for (const char* sub : {"check", "synth", "segment", "hull", "track", "reconstruct", "eval", "export", "demo", "studio",
                          "bench", "make-skeleton", "calibrate", "calibrate intrinsics", "calibrate stereo",
                          "calibrate turntable", "calibrate rig", "import"}) {
    const CliRun r = run(std::string(sub) + " --help");
    EXPECT_EQ(r.status, 0) << sub << ": " << r.out;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub;
  }
  EXPECT_EQ(run("no-such-command").status, 2);
  EXPECT_EQ(run("").status, 2);
}

TEST(Cli, CheckSummarisesAndRejectsBadInput) {
  const auto& cap = small_capture();
  CliRun r = run("check " + cap.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("frames: 8"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("holdout"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("step 45.00 deg"), std::string::npos) << r.out;
  r = run("check --json " + cap.string());
  ASSERT_EQ(r.status, 0);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], 8);
  EXPECT_EQ(j["cameras"].size(), 3u);

  tt::test::TempDir bad;
  std::ofstream(bad / "capture.json") << "{ not json";
  r = run("check " + bad.path().string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("malformed JSON"), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_EQ(run("check /no/such/folder").status, 2);
}

TEST(Cli, ReconstructEndToEndOnSmallCapture) {
  const auto& cap = small_capture();
  tt::test::TempDir d;
  const auto proj = d.path() / "proj";
  const CliRun r = run("reconstruct " + cap.string() + " --out " + proj.string() +
                    " --iterations 1 --voxel-mm 12 --texture-size 256 --json --quiet");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto rep = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  for (const char* k : {"heldout_jaccard", "ground_truth", "energy", "timing_s", "model"}) EXPECT_TRUE(rep.contains(k)) << k;
  EXPECT_TRUE(rep["heldout_jaccard"]["sfs"].is_number());
  EXPECT_TRUE(rep["heldout_jaccard"]["refined"].is_number());
  EXPECT_EQ(rep["heldout_jaccard"]["per_frame"]["refined"].size(), 8u);
  EXPECT_EQ(rep["energy"]["per_iteration"].size(), 1u);
  EXPECT_TRUE(rep["model"]["closed"].get<bool>());
  EXPECT_TRUE(rep["model"]["manifold"].get<bool>());
  EXPECT_EQ(rep["model"]["components"], 1);
  EXPECT_GT(rep["heldout_jaccard"]["refined"].get<double>(), 0.5);
  // A sound capture's model explains its own silhouettes: the quality gate lets it through.
  EXPECT_EQ(rep["quality"], "good") << rep["quality_gate"].dump();
  EXPECT_TRUE(rep["warnings"].empty()) << rep["warnings"].dump();
  // The final silhouette fit: one entry per cycle, each summed XOR no higher than at its start.
  ASSERT_EQ(rep["silhouette_fit"].size(), static_cast<size_t>(tt::pipeline::ProjectSettings{}.fit_cycles)) << rep["silhouette_fit"].dump();
  for (const auto& c : rep["silhouette_fit"]) {
    const auto x = c["xor_px"].get<std::vector<long long>>();
    ASSERT_FALSE(x.empty());
    EXPECT_LE(x.back(), x.front());
  }
  // Restarts of outlier frames: each one says which frames it tried and whether it was kept.
  ASSERT_TRUE(rep["restarts"].is_array()) << rep.dump();
  for (const auto& r : rep["restarts"]) {
    EXPECT_FALSE(r["frames"].empty());
    EXPECT_EQ(r["kept"].get<bool>(), r["total_after"].get<double>() < r["total_before"].get<double>());
  }
  for (const char* f : {"report.json", "model.ply", "model.glb", "initial_hull.ply", "skeleton.json", "iter_01/poses.json",
                        "plots/energy.png", "plots/heldout_jaccard.png", "distance_to_gt.ply"})
    EXPECT_TRUE(tt::test::fs::exists(proj / f)) << f;
  std::printf("small capture: held-out Jaccard SFS %.3f refined %.3f, gt->model mean SFS %.1f mm refined %.1f mm\n",
              rep["heldout_jaccard"]["sfs"].get<double>(), rep["heldout_jaccard"]["refined"].get<double>(),
              rep["ground_truth"]["distance_mm"]["sfs"]["gt_to_model"]["mean"].get<double>(),
              rep["ground_truth"]["distance_mm"]["refined"]["gt_to_model"]["mean"].get<double>());
  // The pipeline's glTF passes the Khronos validator (when Node.js and the module are present).
  {
    nlohmann::json v;
    std::string why;
    if (tt::test::run_gltf_validator(proj / "model.glb", v, why)) {
      EXPECT_EQ(v["errors"], 0) << v.dump();
      EXPECT_EQ(v["warnings"], 0) << v.dump();
      std::printf("glTF validator on the reconstructed model.glb: %d errors, %d warnings\n", v["errors"].get<int>(),
                  v["warnings"].get<int>());
    } else {
      std::printf("glTF validator skipped: %s\n", why.c_str());
    }
  }
  // Rerunning with the same inputs reuses every finished step.
  const CliRun again = run("reconstruct " + cap.string() + " --out " + proj.string() +
                        " --iterations 1 --voxel-mm 12 --texture-size 256 --json --quiet");
  ASSERT_EQ(again.status, 0) << again.out;
  const auto rep2 = nlohmann::json::parse(again.out.substr(again.out.find('{')));
  const auto reused = rep2["reused_steps"].get<std::vector<std::string>>();
  for (const char* step : {"sfs", "initial_hull", "fit", "skin", "track_1", "refine_1", "final", "texture"})
    EXPECT_NE(std::find(reused.begin(), reused.end(), step), reused.end()) << step;
  // eval on the project and on a mesh
  const CliRun ev = run("eval " + proj.string() + " " + cap.string());
  ASSERT_EQ(ev.status, 0) << ev.out;
  EXPECT_TRUE(nlohmann::json::parse(ev.out)["heldout_jaccard"]["refined"].is_number());
  const CliRun em = run("eval " + (proj / "sfs_hull.ply").string() + " " + cap.string());
  ASSERT_EQ(em.status, 0) << em.out;
  EXPECT_TRUE(nlohmann::json::parse(em.out)["heldout_jaccard"]["mesh"].is_number());
  // A refinement setting reruns the iterations only (the steps before them are reused) and is
  // recorded in project.json.
  const CliRun changed = run("reconstruct " + cap.string() + " --out " + proj.string() +
                          " --iterations 1 --voxel-mm 12 --texture-size 256 --outlier-views 0 --fit-cycles 0 --json --quiet");
  ASSERT_EQ(changed.status, 0) << changed.out;
  const auto rep3 = nlohmann::json::parse(changed.out.substr(changed.out.find('{')));
  const auto reused3 = rep3["reused_steps"].get<std::vector<std::string>>();
  for (const char* step : {"sfs", "initial_hull", "fit", "skin"})
    EXPECT_NE(std::find(reused3.begin(), reused3.end(), step), reused3.end()) << step;
  // outlier_views and fit_cycles are read by the refinements (and fit_cycles by the final step),
  // not by the tracking: the first tracking is reused.
  EXPECT_NE(std::find(reused3.begin(), reused3.end(), "track_1"), reused3.end());
  EXPECT_EQ(std::find(reused3.begin(), reused3.end(), "refine_1"), reused3.end());
  std::ifstream pj(proj / "project.json");
  const auto settings = nlohmann::json::parse(pj)["settings"];
  EXPECT_EQ(settings["outlier_views"], 0) << settings.dump();
  EXPECT_EQ(settings["fit_cycles"], 0) << settings.dump();
  EXPECT_TRUE(rep3["silhouette_fit"].empty());
}

// The initial hull's frames: every frame for a still subject (the paper's choice, its rigid hull
// explains every silhouette); for a moving one, the widest window of frames whose rigid hull
// still covers its silhouettes, recorded in the report.
TEST(Cli, InitialHullWindowFollowsTheSubjectsMotion) {
  tt::test::TempDir d;
  const auto still = d.path() / "still";
  CliRun r = run("synth --out " + still.string() + " --motion still --frames 8 --step 45 --size 320x240 --quiet");
  ASSERT_EQ(r.status, 0) << r.out;
  r = run("reconstruct " + still.string() + " --out " + (d.path() / "p_still").string() +
          " --iterations 1 --voxel-mm 12 --no-texture --json --quiet");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto s = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(s["initial_hull"]["span_deg"].get<double>(), 360.0) << s["initial_hull"].dump();
  EXPECT_FALSE(s["initial_hull"]["subject_moved"].get<bool>());
  EXPECT_EQ(s["initial_hull"]["frames"].size(), 8u);
  EXPECT_GE(s["initial_hull"]["tried"][0]["coverage"].get<double>(), 0.985);
  // The first tracking (of the hull of grown silhouettes) is against silhouettes grown as much.
  EXPECT_EQ(s["timing_s"]["iterations"][0]["track_silhouettes"], "grown") << s["timing_s"].dump();

  // A still subject is tracked to one pose for every frame; --per-frame-still keeps each frame's.
  auto frames_differ = [](const tt::test::fs::path& proj) {
    std::ifstream f(proj / "final" / "poses.json");
    const auto frames = nlohmann::json::parse(f)["frames"];
    EXPECT_EQ(frames.size(), 8u);
    for (const auto& fr : frames)
      if (fr != frames[0]) return true;
    return false;
  };
  EXPECT_FALSE(frames_differ(d.path() / "p_still"));
  r = run("reconstruct " + still.string() + " --out " + (d.path() / "p_still_frames").string() +
          " --iterations 1 --voxel-mm 12 --no-texture --per-frame-still --json --quiet");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(frames_differ(d.path() / "p_still_frames"));

  // The paper's choice can be forced; the coverage of every frame still tells that the subject
  // moved (12 frames over a whole turn: the wobble's arms leave the rigid hull).
  const auto moving = d.path() / "wobble";
  r = run("synth --out " + moving.string() + " --motion wobble --frames 12 --step 30 --size 640x480 --quiet");
  ASSERT_EQ(r.status, 0) << r.out;
  r = run("reconstruct " + moving.string() + " --out " + (d.path() / "p_all").string() +
          " --iterations 1 --voxel-mm 12 --no-texture --init-span-deg 360 --json --quiet");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto a = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(a["initial_hull"]["frames"].size(), 12u);
  EXPECT_TRUE(a["initial_hull"]["subject_moved"].get<bool>()) << a["initial_hull"].dump();
  EXPECT_LT(a["initial_hull"]["tried"][0]["coverage"].get<double>(), 0.985);
  EXPECT_TRUE(a["energy"]["sil_per_frame"].is_array());
  EXPECT_EQ(a["energy"]["sil_per_frame"].size(), 12u);
  EXPECT_TRUE(a["energy"]["final"].is_object());
  // The first tracking was against grown silhouettes; the report's energies are against the
  // exact ones: energy.initial that of the placed pose (here, every frame's hull of a moving
  // subject, no step lowered the energy against the grown silhouettes and the poses stayed).
  const auto& it1 = a["timing_s"]["iterations"][0];
  EXPECT_EQ(it1["track_silhouettes"], "grown") << it1.dump();
  EXPECT_GT(it1["track"].get<double>(), 0.0);
  EXPECT_LE(a["energy"]["per_iteration"][0]["total"].get<double>(), a["energy"]["initial"]["total"].get<double>());
  // --first-track-exact (the paper's) reruns the iterations without it.
  r = run("reconstruct " + moving.string() + " --out " + (d.path() / "p_all").string() +
          " --iterations 1 --voxel-mm 12 --no-texture --init-span-deg 360 --first-track-exact --json --quiet");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto x = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  const auto reused = x["reused_steps"].get<std::vector<std::string>>();
  EXPECT_NE(std::find(reused.begin(), reused.end(), "skin"), reused.end()) << x["reused_steps"].dump();
  EXPECT_EQ(std::find(reused.begin(), reused.end(), "track_1"), reused.end()) << x["reused_steps"].dump();
  EXPECT_EQ(x["timing_s"]["iterations"][0]["track_silhouettes"], "exact") << x["timing_s"].dump();
  EXPECT_EQ(x["energy"]["initial"], a["energy"]["initial"]);
  std::printf("initial hull: still subject coverage %.4f (every frame); wobble (12 frames) forced to every frame: %s\n",
              s["initial_hull"]["tried"][0]["coverage"].get<double>(), a["initial_hull"].dump().c_str());
}

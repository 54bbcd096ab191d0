// Stale steps on reopening (issue 22), headless: the studio compares a reopened project with its
// steps.json (the dry run of pipeline::plan_reconstruct), so a project.json edited by hand
// between sessions shows the steps that read the changed setting, and those after them, stale.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/pipeline/reconstruct.hpp"
#include "core/util/file_io.hpp"
#include "tests/test_support.hpp"
#include "tests/ui/demo_fixture.hpp"
#include "ui/host.hpp"
#include "ui/studio.hpp"

namespace {

namespace fs = std::filesystem;
namespace pl = tt::pipeline;

/// The line print_stale printed.
std::string stale_line(const tt::test::ScriptRun& r) {
  const size_t at = r.out.find("stale");
  return at == std::string::npos ? std::string() : r.out.substr(at, r.out.find('\n', at) - at);
}

void edit_project_json(const fs::path& project, const std::string& setting, const nlohmann::json& value) {
  nlohmann::json j = tt::read_json(project / "project.json");
  j["settings"][setting] = value;
  tt::write_json_atomic(project / "project.json", j);
}

TEST(StudioStale, AReopenedProjectShowsTheStepsItsEditedProjectJsonMadeStale) {
  tt::test::TempDir dir;
  setenv("XDG_CONFIG_HOME", (dir / "config").c_str(), 1);
  const auto demo = tt::test::make_demo(dir.path());
  // A whole run (small settings) outside the studio, as the command line would make it.
  pl::ProjectSettings s;
  s.iterations = 1;
  s.voxel_mm = 12;
  s.fit_cycles = 1;
  s.model_triangles = 6000;
  s.texture_size = 256;
  const pl::Project p = pl::create_project(demo.project, demo.capture, s);
  pl::ReconstructOptions o;
  o.settings = s;
  pl::reconstruct(p, o, {});

  auto host = tt::ui::create_headless_host(960, 640);
  tt::ui::Studio studio(*host);
  const auto reopen = [&] {
    const auto r = tt::test::run_script(studio, *host, "open " + demo.project.string() + "\nprint_stale\n");
    EXPECT_FALSE(r.failed) << r.error << "\n" << r.out;
    return stale_line(r);
  };
  EXPECT_EQ(reopen(), "stale");  // everything is as the run left it

  // A refinement setting: the refinement, the final step, the texture, the evaluation, the loop.
  edit_project_json(demo.project, "outlier_views", 1);
  EXPECT_EQ(reopen(), "stale evaluate final loop refine texture");

  // Back to the value it ran with: nothing is stale again.
  edit_project_json(demo.project, "outlier_views", s.outlier_views);
  EXPECT_EQ(reopen(), "stale");

  // The silhouettes' growth: the initial hull and all after it, not plain SFS.
  edit_project_json(demo.project, "grow_px", 4);
  EXPECT_EQ(reopen(), "stale evaluate final fit hull loop refine skin texture track");
}

}  // namespace

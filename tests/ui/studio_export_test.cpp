// Export as asked (issue 24, item 5), headless: the typed path is the file written, in the
// chosen format (glb, OBJ, PLY, checked by their headers), the animation option decides whether
// the glb carries an animation, overwriting asks, and the log names the file.
#include <algorithm>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include "tests/test_support.hpp"
#include "tests/ui/demo_fixture.hpp"
#include "ui/host.hpp"
#include "ui/studio.hpp"

namespace {

namespace fs = std::filesystem;

std::string head(const fs::path& p, size_t n) {
  std::ifstream f(p, std::ios::binary);
  std::string s(n, '\0');
  f.read(s.data(), static_cast<std::streamsize>(n));
  s.resize(static_cast<size_t>(f.gcount()));
  return s;
}

size_t animations(const fs::path& glb) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model m;
  std::string err, warn;
  EXPECT_TRUE(loader.LoadBinaryFromFile(&m, &err, &warn, glb.string())) << err;
  EXPECT_FALSE(m.skins.empty());
  return m.animations.size();
}

bool logged(const tt::ui::Studio& studio, const std::string& text) {
  const auto& m = studio.messages();
  return std::any_of(m.begin(), m.end(), [&](const std::string& s) { return s.find(text) != std::string::npos; });
}

TEST(StudioExport, TypedPathFormatAndOptionsAreHonouredAndOverwritingAsks) {
  tt::test::TempDir dir;
  setenv("XDG_CONFIG_HOME", (dir / "config").c_str(), 1);
  const auto demo = tt::test::make_demo(dir.path());
  const fs::path out = dir / "exports";
  auto host = tt::ui::create_headless_host(1280, 800);
  tt::ui::Studio studio(*host);
  const std::string done = "wait_job 120000\nassert_job_state done\n";
  const auto r = tt::test::run_script(studio, *host,
                                      "open " + demo.project.string() + "\n"
                                      "export_option texture_size 256\n"
                                      "export_option path " + (out / "still.glb").string() + "\n"
                                      "export_option animation false\n"
                                      "export\n" + done +
                                      "export_option path " + (out / "moving.glb").string() + "\n"
                                      "export_option animation true\n"
                                      "export\n" + done +
                                      "export_option format obj\n"  // moving.obj
                                      "export_option texture false\n"
                                      "export\n" + done +
                                      "export_option path " + (out / "mesh").string() + "\n"
                                      "export_option format ply\n"
                                      "export\n" + done);
  ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
  EXPECT_EQ(head(out / "still.glb", 4), "glTF");
  EXPECT_EQ(head(out / "moving.glb", 4), "glTF");
  EXPECT_EQ(animations(out / "still.glb"), 0u);
  EXPECT_GE(animations(out / "moving.glb"), 1u);
  EXPECT_GT(fs::file_size(out / "moving.glb"), fs::file_size(out / "still.glb"));
  const std::string obj = head(out / "moving.obj", fs::file_size(out / "moving.obj"));
  EXPECT_NE(obj.find("\nv "), std::string::npos) << obj.substr(0, 200);
  EXPECT_NE(obj.find("\nf "), std::string::npos);
  EXPECT_EQ(head(out / "mesh.ply", 4), "ply\n");
  EXPECT_NE(head(out / "mesh.ply", 200).find("binary"), std::string::npos);
  // Nothing else was written under another name (no model.glb in the project).
  EXPECT_FALSE(fs::exists(demo.project / "model.glb"));
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_TRUE(e.path().stem() == "still" || e.path().stem() == "moving" || e.path().stem() == "mesh") << e.path();
  for (const char* f : {"still.glb", "moving.glb", "moving.obj", "mesh.ply"})
    EXPECT_TRUE(logged(studio, "wrote " + (out / f).string())) << f;

  // Overwriting asks: "no" leaves the file as it was, "yes" writes it.
  const auto size_before = fs::file_size(out / "still.glb");
  const auto r2 = tt::test::run_script(studio, *host,
                                       "export_option path " + (out / "still.glb").string() + "\n"
                                       "export_option animation true\n"
                                       "export\n"
                                       "wait_frames 2\n"
                                       "assert_job_state done\n"  // still the last export: nothing started
                                       "confirm no\n"
                                       "assert_no_question\n"
                                       "wait_frames 2\n");
  ASSERT_FALSE(r2.failed) << r2.error << "\n" << r2.out;
  EXPECT_NE(r2.out.find("Overwrite"), std::string::npos) << r2.out;
  EXPECT_EQ(fs::file_size(out / "still.glb"), size_before);
  EXPECT_EQ(animations(out / "still.glb"), 0u);
  const auto r3 = tt::test::run_script(studio, *host, "export\nconfirm yes\n" + done);
  ASSERT_FALSE(r3.failed) << r3.error << "\n" << r3.out;
  EXPECT_GE(animations(out / "still.glb"), 1u);
}

}  // namespace

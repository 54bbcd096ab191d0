// End-to-end tests of broken input files (issue "Reliability", the bad-input corpus): a placed
// skeleton file with a cycle, a repeated name, NaN angles or angles of more than a turn, half written; an AMC
// clip with missing channels or bones; a malformed ASF; a glTF body without a skin. Each must
// stop with exit 2 and one line naming the file and what is wrong.
#include <algorithm>
#include <fstream>
#include <functional>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using tt::test::CliRun;

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

void write_text(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

/// Exit 2, exactly one line, and that line contains `what`.
void expect_one_line_error(const CliRun& r, const std::string& what, const std::string& label) {
  EXPECT_EQ(r.status, 2) << label << "\n" << r.out;
  EXPECT_EQ(lines(r.out), 1) << label << "\n" << r.out;
  EXPECT_NE(r.out.find(what), std::string::npos) << label << ": expected \"" << what << "\" in\n" << r.out;
}

/// The default skeleton as a placed skeleton (zero pose), the form `reconstruct --skeleton` reads.
json placed_default() {
  std::ifstream in(fs::path(TT_SOURCE_DIR) / "assets/skeleton/default.json");
  const json s = json::parse(in);
  json pose = json::object();
  for (const auto& b : s["bones"])
    for (const auto& d : b["dofs"]) pose[b["name"].get<std::string>() + "." + d["dof"].get<std::string>()] = 0.0;
  return {{"skeleton", s}, {"pose", pose}, {"source", "edited"}};
}

TEST(BadFilesCli, BrokenSkeletonFilesStopWithOneLineNamingTheFault) {
  tt::test::TempDir dir;
  const fs::path cap = dir / "cap";
  const CliRun made = tt::test::run_cli("synth --out " + cap.string() + " --frames 6 --step 60 --size 240x180 --quiet");
  ASSERT_EQ(made.status, 0) << made.out;
  struct Case {
    const char* name;
    std::function<void(json&)> brk;
    const char* what;
  };
  const std::vector<Case> cases = {
      {"cycle", [](json& j) { j["skeleton"]["bones"][0]["parent"] = j["skeleton"]["bones"][1]["name"]; },
       "bone root: parent back is listed after it (parents come first; a cycle of parents?)"},
      {"unknown_parent", [](json& j) { j["skeleton"]["bones"][2]["parent"] = "nosuch"; }, "bone thorax: unknown parent nosuch"},
      {"two_names", [](json& j) { j["skeleton"]["bones"][4]["name"] = j["skeleton"]["bones"][2]["name"]; },
       "two bones are named thorax"},
      {"twice_freedom", [](json& j) { j["skeleton"]["bones"][2]["dofs"].push_back(j["skeleton"]["bones"][2]["dofs"][0]); },
       "bone thorax: freedom rz given twice"},
      {"nan_angle", [](json& j) { j["pose"]["back.rx"] = "nan"; }, "pose value of back.rx is not a number (\"nan\")"},
      {"outside_limits", [](json& j) { j["pose"]["back.rx"] = 500.0; }, "pose back.rx = 500.000000 is more than a full turn (angles are degrees)"},
      {"scaled_offset", [](json& j) { j["skeleton"]["bones"][2]["rest_offset"][0][0] = 2.0; },
       "bone thorax: rest_offset is not a rotation and translation"},
      {"string_limit", [](json& j) { j["skeleton"]["bones"][2]["dofs"][0]["lo"] = "x"; }, "bone thorax: limit of rz lo is not a number or null (\"x\")"},
  };
  for (const Case& c : cases) {
    json j = placed_default();
    c.brk(j);
    const fs::path f = dir / (std::string(c.name) + ".json");
    write_text(f, j.dump());
    const CliRun r = tt::test::run_cli("reconstruct " + cap.string() + " --out " + (dir / "proj").string() + " --skeleton " +
                                       f.string() + " --voxel-mm 12 --quiet --no-texture");
    expect_one_line_error(r, f.string() + ": " + c.what, c.name);
  }
  // Non-finite numbers and a file cut short are named by the JSON reader.
  const fs::path inf = dir / "infinite.json", half = dir / "half.json";
  std::string text = placed_default().dump();
  write_text(inf, std::string(text).replace(text.find("\"back.rx\":0.0"), 13, "\"back.rx\":1e999"));
  write_text(half, text.substr(0, text.size() / 2));
  expect_one_line_error(tt::test::run_cli("reconstruct " + cap.string() + " --skeleton " + inf.string() + " --quiet"),
                        "key \"back.rx\": non-finite number 1e999", "infinite");
  expect_one_line_error(tt::test::run_cli("reconstruct " + cap.string() + " --skeleton " + half.string() + " --quiet"),
                        half.string() + ": malformed JSON", "half written");
}

TEST(BadFilesCli, BrokenMocapFilesStopWithTheFileAndLineNamed) {
  TT_REQUIRE_SHARED("cmu_mocap/01_01.amc");
  tt::test::TempDir dir;
  const fs::path data = tt::test::shared_data() / "cmu_mocap";
  std::ifstream in(data / "01_01.amc");
  std::vector<std::string> amc;
  for (std::string l; std::getline(in, l) && amc.size() < 200;) amc.push_back(l);
  struct Case {
    const char* name;
    std::function<std::string(const std::string&)> line;  // each line of the clip, changed or not
    const char* what;
  };
  auto first_word = [](const std::string& l) { return l.substr(0, l.find(' ')); };
  const std::vector<Case> cases = {
      {"missing_channel", [&](const std::string& l) { return first_word(l) == "lfemur" ? l.substr(0, l.rfind(' ')) : l; },
       ":30: frame 1, bone lfemur: expected 3 values, got 2"},
      {"missing_bone", [&](const std::string& l) { return first_word(l) == "rtibia" ? std::string("#") : l; },
       "frame 1 lacks bone rtibia"},
      {"unknown_bone", [&](const std::string& l) { return first_word(l) == "lhumerus" ? "lhumerux" + l.substr(8) : l; },
       ":20: frame 1: unknown bone \"lhumerux\""},
  };
  for (const Case& c : cases) {
    const fs::path f = dir / (std::string(c.name) + ".amc");
    std::string text;
    for (const auto& l : amc)
      if (const std::string changed = c.line(l); changed != "#") text += changed + "\n";
    write_text(f, text);
    fs::copy_file(data / "01.asf", dir / (std::string(c.name) + ".asf"));
    const CliRun r = tt::test::run_cli("synth --out " + (dir / c.name).string() + " --motion amc:" + f.string() +
                                       " --frames 4 --size 160x120 --quiet");
    expect_one_line_error(r, f.string(), c.name);
    EXPECT_NE(r.out.find(c.what), std::string::npos) << c.name << "\n" << r.out;
  }
  // A skeleton file cut short and one with a bone of two parents.
  std::ifstream asf_in(data / "01.asf");
  const std::string asf((std::istreambuf_iterator<char>(asf_in)), std::istreambuf_iterator<char>());
  const fs::path cut = dir / "cut.asf", two = dir / "two_parents.asf";
  write_text(cut, asf.substr(0, 3000));
  std::string t = asf;
  t.replace(t.find("lhumerus lradius"), 16, "lhumerus lradius lhumerus");
  write_text(two, t);
  expect_one_line_error(tt::test::run_cli("make-skeleton --asf " + cut.string() + " --out " + (dir / "o.json").string()),
                        "bone lowerneck: missing \"end\"", "cut asf");
  expect_one_line_error(tt::test::run_cli("make-skeleton --asf " + two.string() + " --out " + (dir / "o.json").string()),
                        "hierarchy: bone lhumerus has two parents or a cycle", "two parents");
}

TEST(BadFilesCli, AGltfBodyWithoutASkinIsNamed) {
  tt::test::TempDir dir;
  const fs::path f = dir / "noskin.gltf";
  write_text(f, R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"name": "n"}]})");
  expect_one_line_error(tt::test::run_cli("synth --out " + (dir / "s").string() + " --subject gltf:" + f.string() + " --quiet"),
                        f.string() + ": no skinned mesh (a node with both mesh and skin)", "no skin");
  expect_one_line_error(tt::test::run_cli("synth --out " + (dir / "s").string() + " --subject gltf:" + (dir / "none.glb").string() + " --quiet"),
                        "none.glb: no such file", "no file");
}

TEST(BadFilesCli, AnySkinnedGltfBodyIsASubject) {
  TT_REQUIRE_SHARED("gltf_samples/CesiumMan.glb");
  tt::test::TempDir dir;
  const fs::path out = dir / "s";
  const CliRun r = tt::test::run_cli("synth --out " + out.string() + " --subject gltf:" +
                                     (tt::test::shared_data() / "gltf_samples/CesiumMan.glb").string() +
                                     " --frames 4 --step 90 --size 160x120 --json --quiet");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(json::parse(r.out)["subject"], "CesiumMan") << r.out;
  EXPECT_TRUE(fs::exists(out / "ground_truth/mesh_0003.ply"));
}

}  // namespace

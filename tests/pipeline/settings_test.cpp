// The settings table (pipeline/settings.hpp): one declaration per setting, from which
// project.json, the CLI and the stages' reuse keys are made.
#include <set>

#include <gtest/gtest.h>

#include "core/pipeline/reconstruct.hpp"
#include "core/pipeline/settings.hpp"
#include "core/util/error.hpp"

namespace pl = tt::pipeline;
using nlohmann::json;

TEST(Settings, EverySettingIsDeclaredOnceWithHelpAndTheStagesThatReadIt) {
  const std::set<std::string> kinds = {"sfs", "initial_hull", "fit", "skin", "track", "refine", "final", "texture"};
  std::set<std::string> names, flags;
  for (const auto& d : pl::setting_defs()) {
    EXPECT_TRUE(names.insert(d.name).second) << d.name;
    EXPECT_TRUE(flags.insert(d.flag).second) << d.flag;
    EXPECT_FALSE(d.help.empty()) << d.name;
    EXPECT_FALSE(d.stages.empty()) << d.name;
    for (const auto& s : d.stages) EXPECT_TRUE(kinds.count(s)) << d.name << " reads unknown stage " << s;
  }
  // Every setting is in project.json's settings, and nothing else is.
  const json j = pl::settings_to_json(pl::ProjectSettings{});
  EXPECT_EQ(j.size(), names.size());
  for (const auto& n : names) EXPECT_TRUE(j.contains(n)) << n;
}

TEST(Settings, JsonRoundTripAndDefaultsAreValid) {
  pl::ProjectSettings s;
  EXPECT_NO_THROW(pl::validate_settings(s, "defaults"));
  s.iterations = 2;
  s.optimizer = tt::track::Optimizer::kPowell;
  s.backend = tt::track::RenderBackend::kGl;
  s.fit_weights = false;
  s.voxel_mm = 7.5;
  const json j = pl::settings_to_json(s);
  EXPECT_EQ(j["optimizer"], "powell");
  EXPECT_EQ(j["backend"], "gl");
  EXPECT_EQ(pl::settings_to_json(pl::settings_from_json(j, "test")), j);
  // Missing keys take their defaults.
  EXPECT_EQ(pl::settings_from_json(json::object(), "test").iterations, pl::ProjectSettings{}.iterations);
}

TEST(Settings, BadValuesAreInputErrorsNamingTheSettingAndItsRange) {
  auto message = [](const json& j) {
    try {
      pl::settings_from_json(j, "project.json");
    } catch (const tt::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message({{"voxel_mm", 0.1}}).find("voxel_mm"), std::string::npos);
  EXPECT_NE(message({{"voxel_mm", 0.1}}).find("0.5 to 50"), std::string::npos);
  EXPECT_NE(message({{"iterations", 2.5}}).find("an integer"), std::string::npos);
  EXPECT_NE(message({{"optimizer", "newton"}}).find("fast powell"), std::string::npos);
  EXPECT_NE(message({{"fit_weights", "yes"}}).find("true or false"), std::string::npos);
  EXPECT_NE(message({{"no_such", 1}}).find("unknown setting \"no_such\""), std::string::npos);
  pl::ProjectSettings s;
  EXPECT_THROW(pl::set_setting_text(s, *pl::find_setting("grow_px"), "6px", "--grow-px"), tt::InputError);
  pl::set_setting_text(s, *pl::find_setting("grow_px"), "9", "--grow-px");
  EXPECT_EQ(s.grow_px, 9);
  s.outlier_views = 99;
  EXPECT_THROW(pl::validate_settings(s, "x"), tt::InputError);
}

TEST(Settings, StageSettingsHoldWhatTheStageReads) {
  const pl::ProjectSettings s;
  const json tr = pl::stage_settings(s, "track");
  EXPECT_TRUE(tr.contains("optimizer"));
  EXPECT_TRUE(tr.contains("grow_px"));
  EXPECT_FALSE(tr.contains("iterations"));  // a tracking does not depend on how many follow it
  EXPECT_TRUE(pl::stage_settings(s, "refine").contains("iterations"));
  EXPECT_EQ(pl::stage_settings(s, "texture"), json({{"texture_size", s.texture_size}}));
}

TEST(Stages, NamesAndDownstream) {
  pl::ProjectSettings s;
  s.iterations = 2;
  const std::vector<std::string> want = {"silhouettes", "sfs", "initial_hull", "fit", "skin", "track_1", "refine_1",
                                         "track_2", "refine_2", "final", "texture", "evaluate"};
  EXPECT_EQ(pl::stage_names(s), want);
  // Plain SFS is the evaluation's baseline and what the initial hull measures the masks' noise by.
  EXPECT_EQ(pl::downstream_stages(s, "sfs"), std::vector<std::string>(want.begin() + 2, want.end()));
  EXPECT_EQ(pl::downstream_stages(s, "refine_2"), std::vector<std::string>({"final", "texture", "evaluate"}));
  const auto d = pl::downstream_stages(s, "initial_hull");
  EXPECT_EQ(d, std::vector<std::string>(want.begin() + 3, want.end()));
  EXPECT_TRUE(pl::downstream_stages(s, "texture").empty());
}

#pragma once
// What each stage's reuse key is made of, declared once for the run (method_stages.hpp) and for
// the dry run: plan_reconstruct() computes every stage's key as reconstruct() would, without
// running a stage, and says which stages a run would reuse and which it would run.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/capture/capture.hpp"
#include "core/pipeline/reconstruct.hpp"
#include "core/silhouette/input_sanity.hpp"

namespace tt::pipeline {

/// A keyed stage: its key is stage_key(kind, the settings its kind reads + options, the keys of
/// `inputs` in order); it is reused when steps.json records that key and every output exists.
/// The stage functions name their files by these outputs, in this order.
struct StageSpec {
  std::string kind;
  nlohmann::json options;           // what else its result depends on (null: nothing)
  std::vector<std::string> inputs;  // the stages whose results it reads
  std::vector<std::filesystem::path> outputs;
};
/// The spec of a keyed stage (sfs, initial_hull, fit, skin, track_K, refine_K, final, texture);
/// subject_moved is the initial hull's finding, which the refinements read.
StageSpec stage_spec(const Project& p, const ProjectSettings& s, const std::string& stage, bool subject_moved);
/// The key of a stage from its spec and the keys of the stages before it.
std::string spec_key(const StageSpec& spec, const ProjectSettings& s, const std::map<std::string, std::string>& keys);

/// The reconstruct cameras' silhouettes as the silhouettes stage makes them (the capture's masks,
/// or segmented), checked (input_sanity.hpp: a camera whose masks fill the image is dropped), and
/// the stage's key: the capture's capture.json and the cameras left out.
struct CheckedSilhouettes {
  silhouette::SilhouetteSet sils;
  silhouette::InputFindings found;
  std::string key;
};
CheckedSilhouettes checked_silhouettes(const Project& p, const capture::Capture& cap, const JobContext& ctx);

/// Whether the subject moved: the rigid hull of every frame (initial_hull.json's first window)
/// did not cover `init_coverage` of the silhouettes.
bool subject_moved(const nlohmann::json& initial_hull_info, double init_coverage);

/// The operator's placement that replaces the fit stage (options.skeleton_file, else the
/// project's skeleton.json when its source is "edited"), with the text skeleton.json holds once
/// the stage has run (its key is that text's hash); nullopt: the automatic fit.
struct OperatorSkeleton {
  PlacedSkeleton placed;
  std::string text;
};
std::optional<OperatorSkeleton> operator_skeleton(const Project& p, const ReconstructOptions& o);

/// InputError for invalid settings, or for a stage in options.until or options.force that the
/// settings' stage list does not have.
void check_reconstruct_options(const Project& p, const ReconstructOptions& o);

/// What a run would do with one stage.
struct StagePlan {
  enum class Action {
    kReuse,   // its recorded key matches and its outputs exist
    kRun,     // computed (and its key recorded)
    kAlways,  // not keyed: runs every time (silhouettes, evaluate; final without iterations)
    kGiven,   // the operator's skeleton stands for the fit
    kSkip,    // not run at all (texture with --no-texture, stages after --stage)
  };
  std::string stage;
  Action action = Action::kRun;
  std::string reason;        // why it runs or is skipped
  std::string key;           // empty when it cannot be known before an earlier stage has run
  std::string recorded_key;  // steps.json's, empty when it never ran
};
const char* action_name(StagePlan::Action a);

/// The dry run: every stage of reconstruct(p, o) in order, with the key it would have and what
/// the run would do, from project.json's settings as given in o, steps.json and the project's
/// files; runs no stage and writes nothing. The silhouettes' key needs the masks read (and
/// segmented where the capture has none); `silhouettes_key` gives it when already known.
/// InputError as reconstruct().
std::vector<StagePlan> plan_reconstruct(const Project& p, const ReconstructOptions& o, const JobContext& ctx = {},
                                        const std::string* silhouettes_key = nullptr);
/// {"project", "capture", "stages": [{stage, action, reason, key, recorded_key}], "run": [...], "reuse": [...]}.
nlohmann::json plan_json(const Project& p, const std::vector<StagePlan>& plan);

}  // namespace tt::pipeline

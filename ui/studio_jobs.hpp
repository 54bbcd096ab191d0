#pragma once
// The steps the studio can run in the background (issue 9, item 6). Each step is one entry that
// calls a core function with copies of the studio's inputs; hooking a new core stage is one
// entry in studio_jobs.cpp. Steps publish intermediate results as immutable snapshots.
#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/capture/capture.hpp"
#include "core/geometry/mesh.hpp"
#include "core/pipeline/project.hpp"
#include "core/pipeline/reconstruct.hpp"
#include "core/util/job.hpp"
#include "ui/snapshot.hpp"

namespace tt::ui {

/// What the export dialog asked for.
struct ExportRequest {
  std::filesystem::path path;  // .glb, .obj or .ply: the format
  bool animation = true;       // glTF: the tracked poses as an animation
  bool texture = true;         // bake a texture from the capture's views
  int frame = 0;               // OBJ/PLY: the frame whose pose shapes the mesh
};

/// Copies of what a step reads (taken on the UI thread when it starts).
struct JobInputs {
  std::shared_ptr<const capture::Capture> capture;
  pipeline::Project project;
  std::shared_ptr<const pipeline::PlacedSkeleton> skeleton;
  std::shared_ptr<const body::SkinnedModel> model;  // the current skinned model, if any
  std::vector<Eigen::VectorXd> poses;                // its tracked poses (may be empty)
  std::filesystem::path model_dir;                   // where the model lives (final/, iter_NN/)
  geometry::Mesh rigid;                              // the shown mesh when there is no skinned model
  int texture_size = 1024;                           // export options
  ExportRequest export_request;
};

/// What a running step hands back to the UI.
struct JobOutputs {
  Latest<std::vector<Eigen::VectorXd>> poses;  // θ_t while tracking improves them
  Latest<body::SkinnedModel> model;             // a new skinned model (refinement)
  Latest<pipeline::PlacedSkeleton> skeleton;    // the automatic guess
  Latest<std::string> written;                  // a file the step wrote, described for the log
  std::atomic<bool> project_changed{false};    // files were written: reload at the end
};

struct StepDef {
  std::string name;        // script/CLI name: "check", "track", ...
  std::string label;       // shown in the jobs panel
  std::string missing;     // non-empty: why this build cannot run it (button disabled)
  std::function<void(const JobContext&, const JobInputs&, JobOutputs&)> run;
  bool uses_skeleton = false;  // marked stale when the skeleton is edited after it ran
};

const std::vector<StepDef>& studio_steps();
/// The options of the loop step's run (the project's settings, its skeleton.json when edited):
/// what the studio's stale marks are planned with.
pipeline::ReconstructOptions loop_options(const pipeline::Project& project);
const StepDef* find_step(const std::string& name);

}  // namespace tt::ui

#pragma once
// The subjects of synthetic captures: the built-in mannequin, and real skinned bodies from the
// shared data folder (MakeHuman, CesiumMan) through the body room's loaders.
#include <filesystem>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/body/skinning.hpp"

namespace tt::synth {

namespace fs = std::filesystem;

enum class SubjectKind { kMannequin, kMakeHuman, kCesiumMan, kGltf };

/// A skinned subject and the pose it stands in at the start (its A-pose).
struct Subject {
  std::string name;            // "mannequin", "makehuman", "cesiumman", or a caller's name
  body::SkinnedModel model;    // rest mesh at θ = 0, weights, skeleton
  Eigen::VectorXd base_pose;   // θ of the A-pose every motion is added to
  cv::Mat texture;             // optional BGR texture for model.rest.uvs (else vertex colours)
};

/// "mannequin" | "makehuman" | "cesiumman" | "gltf:FILE" (any skinned glTF body, its file into
/// *file) -> kind; InputError naming the accepted values.
SubjectKind parse_subject(const std::string& s, fs::path* file = nullptr);
std::string subject_name(SubjectKind k);

/// The one place that finds the shared data folder: $TT_SHARED_DATA when set and not empty,
/// else `fallback` (the app passes its compiled default TT_SHARED_DATA_DEFAULT).
fs::path shared_data_dir(const fs::path& fallback = {});

/// The built-in mannequin on the default skeleton (built once per process, then copied).
const Subject& mannequin();

/// Loads a subject; makehuman and cesiumman need `shared_data` (InputError naming the missing
/// file and the TT_SHARED_DATA setting when absent), kGltf its `file`.
Subject load_subject(SubjectKind kind, const fs::path& shared_data, const fs::path& file = {});

}  // namespace tt::synth

#pragma once
// The record of finished stages in a project folder (steps.json: {stage: key}). A stage's key
// is the hash of its name, its serialised options (the settings it reads, and what else its
// result depends on) and its inputs' keys; a stage whose recorded key matches and whose outputs
// exist is reused instead of run.
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tt::pipeline {

/// FNV-1a of a text, as 16 hex digits.
std::string hash_text(const std::string& s);
/// The key of a stage: hash of kind, options (dumped JSON) and the input keys in order.
std::string stage_key(const std::string& kind, const nlohmann::json& options, const std::vector<std::string>& input_keys);

/// The key steps.json records for a stage; empty when there is none or it is not a string.
std::string recorded_key(const nlohmann::json& steps, const std::string& stage);

class StageLog {
 public:
  /// reuse false: nothing is reused (every stage runs), the keys are still recorded.
  StageLog(std::filesystem::path file, bool reuse, std::set<std::string> force = {});
  /// Whether the stage's recorded key is `key` and every output exists.
  bool fresh(const std::string& stage, const std::string& key, const std::vector<std::filesystem::path>& outputs) const;
  /// Records a fresh stage as reused (once its outputs were read).
  void mark_reused(const std::string& stage) { reused_.push_back(stage); }
  /// Records a stage as run with this key (written at once, so a cancelled run keeps it).
  void done(const std::string& stage, const std::string& key);
  const std::vector<std::string>& reused() const { return reused_; }
  const std::vector<std::string>& ran() const { return ran_; }

 private:
  std::filesystem::path file_;
  nlohmann::json j_ = nlohmann::json::object();
  bool reuse_ = true;
  std::set<std::string> force_;
  std::vector<std::string> reused_, ran_;
};

}  // namespace tt::pipeline

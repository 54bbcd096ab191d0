#include "core/pipeline/stage_log.hpp"

#include <cstdint>
#include <cstdio>

#include "core/util/file_io.hpp"

namespace tt::pipeline {

std::string hash_text(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  char b[20];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

std::string stage_key(const std::string& kind, const nlohmann::json& options, const std::vector<std::string>& input_keys) {
  std::string s = kind + "\n" + options.dump();
  for (const auto& k : input_keys) s += "\n" + k;
  return hash_text(s);
}

std::string recorded_key(const nlohmann::json& steps, const std::string& stage) {
  const auto it = steps.find(stage);
  return it != steps.end() && it->is_string() ? it->get<std::string>() : std::string();
}

StageLog::StageLog(std::filesystem::path file, bool reuse, std::set<std::string> force)
    : file_(std::move(file)), reuse_(reuse), force_(std::move(force)) {
  if (std::filesystem::exists(file_)) {
    const nlohmann::json j = read_json(file_);
    if (j.is_object()) j_ = j;
  }
}

bool StageLog::fresh(const std::string& stage, const std::string& key, const std::vector<std::filesystem::path>& outputs) const {
  if (!reuse_ || force_.count(stage) || recorded_key(j_, stage) != key) return false;
  for (const auto& p : outputs)
    if (!std::filesystem::exists(p)) return false;
  return true;
}

void StageLog::done(const std::string& stage, const std::string& key) {
  j_[stage] = key;
  ran_.push_back(stage);
  write_json_atomic(file_, j_);
}

}  // namespace tt::pipeline

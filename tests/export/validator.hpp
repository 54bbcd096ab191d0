#pragma once
// Runs the Khronos glTF validator (npm gltf-validator, through tests/export/validate_gltf.js)
// when Node.js and the module are present: $TT_NODE_MODULES or <source>/.cache/node/node_modules.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/test_support.hpp"

namespace tt::test {

inline std::string node_modules() {
  if (const char* e = std::getenv("TT_NODE_MODULES"); e && *e) return e;
  return (source_dir() / ".cache/node/node_modules").string();
}

/// Fills `report` ({errors, warnings, infos, hints, messages}); false (with why) when node or
/// the module is missing.
inline bool run_gltf_validator(const std::filesystem::path& glb, nlohmann::json& report, std::string& why) {
  if (std::system("command -v node >/dev/null 2>&1") != 0) {
    why = "node is not installed";
    return false;
  }
  const std::string mods = node_modules();
  if (!fs::exists(fs::path(mods) / "gltf-validator" / "package.json")) {
    why = "gltf-validator not found under " + mods + " (run ./turntable setup or set TT_NODE_MODULES)";
    return false;
  }
  const std::string cmd = "node '" + (source_dir() / "tests/export/validate_gltf.js").string() + "' '" + mods + "' '" +
                          glb.string() + "'";
  std::unique_ptr<FILE, int (*)(FILE*)> p(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  char buf[4096];
  while (p && fgets(buf, sizeof buf, p.get())) out += buf;
  if (out.empty()) {  // the validator itself failed: count it as an error, not a skip
    report = {{"errors", 1}, {"warnings", 0}, {"infos", 0}, {"hints", 0}, {"messages", {"validator produced no report: " + cmd}}};
    return true;
  }
  report = nlohmann::json::parse(out);
  return true;
}

}  // namespace tt::test

#pragma once
// Atomic file writes (temporary file in the same folder, then rename) and small helpers.
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "core/util/error.hpp"

namespace tt {

namespace fs = std::filesystem;

/// Writes bytes to path atomically; creates parent folders.
void write_file_atomic(const fs::path& path, std::string_view bytes);

/// Calls writer(tmp_path) to produce the file, then renames tmp_path to path.
void write_atomic_with(const fs::path& path, const std::function<void(const fs::path&)>& writer);

/// Removes what writers killed mid-write left under dir: write_atomic_with's `NAME.tmpDIGITS`
/// files and `.tt_export_DIGITS` folders. Only for a folder one process writes at a time.
/// Returns how many were removed.
int remove_stale_temporaries(const fs::path& dir);

/// Reads a whole file; throws InputError naming the file when it cannot be read.
std::string read_file(const fs::path& path);

/// Reads and parses a JSON file; InputError naming the file and position on malformed JSON.
nlohmann::json read_json(const fs::path& path);

/// Runs read(), which interprets JSON from `file`: a key missing or of the wrong type (nlohmann's
/// type and range errors) becomes an InputError naming the file.
template <class F>
auto with_json_errors(const fs::path& file, F&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file.string() + ": " + e.what());
  }
}

/// Writes JSON atomically, pretty-printed with 2 spaces.
void write_json_atomic(const fs::path& path, const nlohmann::json& j);

}  // namespace tt

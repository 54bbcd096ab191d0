#include "core/util/file_io.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <regex>
#include <random>
#include <sstream>
#include <vector>

#include "core/util/error.hpp"

namespace tt {

namespace {
fs::path temp_sibling(const fs::path& path) {
  static thread_local std::mt19937_64 rng{std::random_device{}()};
  fs::path tmp = path;
  tmp += ".tmp" + std::to_string(rng() % 1000000000ULL);
  return tmp;
}
// Finds the first numeric token that overflows a double; names its line and nearest key.
std::string locate_non_finite(const std::string& text) {
  static const std::regex num(R"(-?\d+(\.\d+)?[eE][+-]?\d+)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), num); it != std::sregex_iterator(); ++it) {
    if (std::isfinite(std::strtod(it->str().c_str(), nullptr))) continue;
    const auto pos = static_cast<size_t>(it->position());
    const long line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n');
    std::string key = "?";
    const auto colon = text.rfind("\":", pos);
    if (colon != std::string::npos) {
      const auto open = text.rfind('"', colon - 1);
      if (open != std::string::npos) key = text.substr(open + 1, colon - open - 1);
    }
    return "line " + std::to_string(line) + ", key \"" + key + "\": non-finite number " + it->str();
  }
  return "non-finite number";
}

}  // namespace

void write_atomic_with(const fs::path& path, const std::function<void(const fs::path&)>& writer) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  const fs::path tmp = temp_sibling(path);
  try {
    writer(tmp);
    fs::rename(tmp, path);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

void write_file_atomic(const fs::path& path, std::string_view bytes) {
  write_atomic_with(path, [&](const fs::path& tmp) {
    // A folder that cannot be written or a full disk is the environment's fault, not the
    // program's: an InputError naming the file and the system's reason.
    errno = 0;
    std::ofstream out(tmp, std::ios::binary);
    if (!out) input_error(path.string() + ": cannot write (" + std::strerror(errno ? errno : EACCES) + ")");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) input_error(path.string() + ": writing failed (" + std::strerror(errno ? errno : EIO) + "; is the disk full?)");
  });
}

int remove_stale_temporaries(const fs::path& dir) {
  static const std::regex tmp_file(R"(.+\.tmp[0-9]+)"), export_dir(R"(\.tt_export_[0-9]+)");
  std::vector<fs::path> stale;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if ((it->is_regular_file() && std::regex_match(name, tmp_file)) || (it->is_directory() && std::regex_match(name, export_dir))) {
      stale.push_back(it->path());
      if (it->is_directory()) it.disable_recursion_pending();
    }
  }
  for (const auto& p : stale) fs::remove_all(p, ec);
  return static_cast<int>(stale.size());
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) input_error(path.string() + ": cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

nlohmann::json read_json(const fs::path& path) {
  const std::string text = read_file(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    input_error(path.string() + ": malformed JSON (" + e.what() + ")");
  } catch (const nlohmann::json::out_of_range&) {
    // A number too large for a double: JSON's only way to spell a non-finite value.
    input_error(path.string() + ": " + locate_non_finite(text));
  }
}

void write_json_atomic(const fs::path& path, const nlohmann::json& j) {
  write_file_atomic(path, j.dump(2) + "\n");
}

}  // namespace tt

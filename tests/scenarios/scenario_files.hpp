// Shipped scenarios and variants of them for the closed-loop tests.
#pragma once

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "mmh/common/error.hpp"
#include "mmh/scenario/scenario.hpp"

namespace mmh::sim::testing {

inline std::string scenarioPath(const std::string& name) {
  return std::string(MMH_CONFIG_DIR) + "/scenarios/" + name + ".yaml";
}

/// A copy of the shipped scenario `name` with `from` replaced by `to` (empty when `from` is not
/// in it), in a copy of config/ of its own: the scenario's relative paths resolve as shipped.
inline std::string variantOf(const std::string& name, const std::string& from,
                             const std::string& to) {
  std::ifstream in(scenarioPath(name));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find(from);
  if (at == std::string::npos) return "";
  text.replace(at, from.size(), to);
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() /
      ("mmh_variant_" + name + "_" + std::to_string(std::hash<std::string>{}(from + to)));
  fs::create_directories(dir / "scenarios");
  for (const auto& e : fs::directory_iterator(MMH_CONFIG_DIR)) {
    if (e.is_regular_file()) {
      fs::copy_file(e.path(), dir / e.path().filename(), fs::copy_options::overwrite_existing);
    } else if (e.is_directory() && e.path().filename() != "scenarios") {
      fs::copy(e.path(), dir / e.path().filename(),
               fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    }
  }
  const std::string path = (dir / "scenarios" / (name + ".yaml")).string();
  std::ofstream(path) << text;
  return path;
}

/// The InputError's text loading the scenario raises ("" when it loads).
inline std::string loadError(const std::string& path) {
  try {
    loadScenario(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace mmh::sim::testing

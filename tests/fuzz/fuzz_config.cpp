// Fuzzes the strict YAML loaders: the first byte picks which file of a copy of config/ the rest of
// the input replaces (a scenario, a system file or a ROS camera_info), then the scenario is
// loaded. Bad input must come back as InputError, nothing else.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "mmh/common/camera_model.hpp"
#include "mmh/common/error.hpp"
#include "mmh/scenario/scenario.hpp"

namespace fs = std::filesystem;

namespace {

fs::path g_dir;
const char* const kTargets[] = {"scenarios/straight.yaml",
                                "robot.yaml",
                                "camera.yaml",
                                "perception.yaml",
                                "navigation.yaml",
                                "site.yaml",
                                "mission.yaml",
                                "ost.yaml",
                                "mapping.yaml",
                                "manipulation.yaml"};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_dir = fs::temp_directory_path() / ("mmh_fuzz_config_" + std::to_string(::getpid()));
  fs::remove_all(g_dir);
  fs::copy(MMH_CONFIG_DIR, g_dir, fs::copy_options::recursive);
  std::ofstream(g_dir / "ost.yaml") << "image_width: 640\n";
  std::ofstream(g_dir / "camera_info.yaml") << "camera:\n  camera_info: ost.yaml\n";
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::size_t n = sizeof(kTargets) / sizeof(kTargets[0]);
  const fs::path target = g_dir / kTargets[data[0] % n];
  const std::string original = slurp(target);
  std::ofstream(target, std::ios::binary)
      .write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  try {
    if (std::string(kTargets[data[0] % n]) == "ost.yaml") {  // a ROS camera_info file
      mmh::loadCameraFile((g_dir / "camera_info.yaml").string());
    } else {
      mmh::sim::loadScenario((g_dir / "scenarios/straight.yaml").string());
    }
  } catch (const mmh::InputError&) {
    // The expected answer to bad input.
  }
  std::ofstream(target, std::ios::binary) << original;
  return 0;
}

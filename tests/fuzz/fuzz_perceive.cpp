// Fuzzes the image path of `mmh perceive`: the input is written as the image file and the whole
// command runs on it (decode, size check, landmark pipeline, output files). Bad input must come
// back as InputError, nothing else.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "mmh/common/error.hpp"
#include "perceive.hpp"

namespace fs = std::filesystem;

namespace {
fs::path g_dir;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_dir = fs::temp_directory_path() / ("mmh_fuzz_perceive_" + std::to_string(::getpid()));
  fs::create_directories(g_dir);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string image = (g_dir / "input.img").string();
  std::ofstream(image, std::ios::binary)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    mmh::app::perceiveImage(image, std::string(MMH_CONFIG_DIR) + "/perceive_camera.yaml",
                            std::string(MMH_CONFIG_DIR) + "/perception.yaml",
                            (g_dir / "out").string());
  } catch (const mmh::InputError&) {
    // The expected answer to bad input.
  }
  return 0;
}

// Fuzzes `mmh map`'s readers: the first byte picks the format (b: OctoMap .bt, p: PCD, anything
// else: a map_server PGM with a fixed YAML beside it), the rest is the file. Bad input must come
// back as InputError, nothing else.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "mmh/common/error.hpp"
#include "mmh/mapping/map_file.hpp"

namespace fs = std::filesystem;

namespace {
fs::path g_dir;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_dir = fs::temp_directory_path() / ("mmh_fuzz_map_" + std::to_string(::getpid()));
  fs::create_directories(g_dir);
  std::ofstream(g_dir / "map.yaml") << "image: map.pgm\nmode: trinary\nresolution: 0.05\n"
                                       "origin: [0.0, 0.0, 0.0]\nnegate: 0\n"
                                       "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const char kind = static_cast<char>(data[0]);
  const std::string path =
      (g_dir / (kind == 'b' ? "map.bt" : (kind == 'p' ? "map.pcd" : "map.pgm"))).string();
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  try {
    mmh::mapping::readMapFile(kind == 'b' || kind == 'p' ? path : (g_dir / "map.yaml").string());
  } catch (const mmh::InputError&) {
    // The expected answer to bad input.
  }
  return 0;
}

// A D-NeRF transforms_train.json on any bytes, its frames pointing at a valid 2x2 PNG:
// a FormatError or a split, never a crash.
#include <filesystem>

#include "fuzz_file.h"
#include "mhg/dataset/dnerf.h"
#include "mhg/imaging/png.h"
#include "mhg/scene/format_error.h"

namespace {

const std::string& datasetDir() {
  static const std::string dir = [] {
    const std::string d = mhg::fuzz::folder() + "/dnerf";
    std::filesystem::create_directories(d + "/train");
    const unsigned char rgb[12] = {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255};
    mhg::writePngBytes(d + "/train/r_000.png", 2, 2, rgb);
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string dir = datasetDir();
  std::ofstream(dir + "/transforms_train.json", std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    mhg::dataset::ReadOptions o;
    o.masks = false;
    const mhg::dataset::Split s = mhg::dataset::readSplit(dir, "train", o);
    for (const auto& v : s.views)
      if (v.image.width != 2) __builtin_trap();
  } catch (const mhg::FormatError&) {
  }
  return 0;
}

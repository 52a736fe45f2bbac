// bundle.json on any bytes, beside a valid gaussians.ply: a FormatError or a bundle that
// validates, never a crash.
#include <filesystem>

#include "fuzz_file.h"
#include "mhg/bundle/model_bundle.h"
#include "mhg/scene/format_error.h"
#include "mhg/scene/ply.h"

namespace {

const std::string& bundleDir() {
  static const std::string dir = [] {
    const std::string d = mhg::fuzz::folder() + "/bundle";
    std::filesystem::create_directories(d);
    mhg::GaussianCloud c;
    c.resize(4, 0);
    for (size_t i = 0; i < 4; ++i) {
      c.positions[3 * i] = static_cast<float>(i);
      c.rotations[4 * i] = 1.0f;
      c.nodeIds[i] = static_cast<int32_t>(i % 2);
    }
    mhg::writePly(d + "/" + mhg::kBundleGaussians, c);
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string dir = bundleDir();
  std::ofstream(dir + "/" + mhg::kBundleJson, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    const mhg::ModelBundle b = mhg::readBundle(dir);
    if (!b.validate().empty()) __builtin_trap();  // what readBundle returns has been validated
  } catch (const mhg::FormatError&) {
  }
  return 0;
}

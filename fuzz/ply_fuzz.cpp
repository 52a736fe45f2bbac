// The PLY reader on any bytes: a FormatError or a cloud, never a crash.
#include "fuzz_file.h"
#include "mhg/scene/format_error.h"
#include "mhg/scene/ply.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mhg::fuzz::writeFile("in.ply", data, size);
  try {
    const mhg::GaussianCloud c = mhg::readPly(path);
    if (c.positions.size() != 3 * c.size()) __builtin_trap();
  } catch (const mhg::FormatError&) {
  }
  return 0;
}

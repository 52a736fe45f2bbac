// networks.pt on any bytes, read for a two-node bundle of a small network: a FormatError or a
// bank that validates, never a crash and never another exception. The zip is opened by
// LibTorch's reader (Debian's build, uninstrumented: ASan sees its heap through the allocator
// and intercepted libc calls); everything after, the pickle and every tensor view, is ours.
// LibTorch 1.13's zip reader leaks its miniz state (about 0.7 KB) on every archive it cannot
// open (upstream: its constructor throws before the destructor that would free it), so leaks
// from inside libtorch_cpu are suppressed; a leak of ours still stops the run.
#include <c10/util/Logging.h>

#include "fuzz_file.h"
#include "mhg/networks/archive.h"
#include "mhg/scene/format_error.h"

extern "C" const char* __lsan_default_suppressions() { return "leak:libtorch_cpu.so\n"; }

// Every c10::Error records a symbolised backtrace (dladdr per frame), a third of the time of a
// run; the reader cuts the message at its first line anyway.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  c10::SetStackTraceFetcher([] { return std::string(); });
  return 0;
}

namespace {

mhg::NetworkConfig smallConfig() {
  mhg::NetworkConfig c;
  c.positionBands = 1;
  c.timeBands = 1;
  c.width = 4;
  c.hiddenLayers = 1;
  return c;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const mhg::NetworkConfig config = smallConfig();
  const std::string path = mhg::fuzz::writeFile("networks.pt", data, size);
  try {
    const mhg::NetworkBank bank = mhg::networks::readNetworks(path, config, mhg::InputNormalization{}, 2);
    if (bank.size() != 2 || !bank.validate().empty()) __builtin_trap();
  } catch (const mhg::FormatError&) {
  }
  return 0;
}

// A journal file of any bytes, opened by a server of a four-node model: replayed, or refused
// with std::runtime_error, never a crash. The header is the right one half the time, so the
// fuzzer reaches the records.
#include <memory>
#include <stdexcept>

#include "../tests/support/random_tree.h"
#include "fuzz_file.h"
#include "mhg/control/journal.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const auto tree = std::make_shared<const mhg::MotionTree>(mhg::test::randomTree(4, 3));
  static const auto engine = std::make_shared<mhg::MotionEngine>(tree, mhg::test::randomBank(4, 7));
  const mhg::JournalIdentity id{"fuzz", 1000, 4};
  std::string text(reinterpret_cast<const char*>(data), size);
  if (size && (data[0] & 1)) text = id.header() + "\n" + text.substr(1);
  const std::string path = mhg::fuzz::writeFile("journal", reinterpret_cast<const uint8_t*>(text.data()), text.size());
  mhg::MotionController controller(engine, 2.0, 2.0, [] { return 100.0; });
  try {
    mhg::Journal j(path, id, controller, [](const std::string&) {}, 0);
    if (controller.state()->nodes.size() != 4) __builtin_trap();
  } catch (const std::runtime_error&) {
  }
  return 0;
}

// The command grammar (mhg-ctl's words, desktop scripts, journal records) on any line: a
// command that validates and prints back to itself, or std::invalid_argument.
#include <stdexcept>
#include <string>

#include "mhg/control/command_text.h"
#include "mhg/control/command_table.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string line(reinterpret_cast<const char*>(data), size);
  try {
    const mhg::Command c = mhg::parseCommand(mhg::splitWords(line), "fuzz");
    if (!mhg::validate(c, nullptr).empty()) __builtin_trap();
    // What it prints parses to the same words.
    const std::string text = mhg::commandText(c);
    if (mhg::commandText(mhg::parseCommand(mhg::splitWords(text), "fuzz")) != text) __builtin_trap();
  } catch (const std::invalid_argument&) {
  }
  return 0;
}

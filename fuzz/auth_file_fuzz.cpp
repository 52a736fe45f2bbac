// The auth file on any text: a table whose every holder is found by name, or an error
// naming the line.
#include <stdexcept>
#include <string>

#include "mhg/auth/auth_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const mhg::auth::AuthTable t =
        mhg::auth::AuthTable::parse(std::string_view(reinterpret_cast<const char*>(data), size), "auth");
    for (const mhg::auth::Principal& p : t.principals())
      if (!t.named(p.name)) __builtin_trap();
  } catch (const std::invalid_argument& e) {
    if (std::string(e.what()).rfind("auth:", 0) != 0) __builtin_trap();
  }
  return 0;
}

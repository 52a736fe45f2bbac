#pragma once
// For readers that take a path: the input written to a file in this process's own folder.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

namespace mhg::fuzz {

inline const std::string& folder() {
  static const std::string dir = [] {
    char name[] = "/tmp/mhg-fuzz-XXXXXX";
    const char* made = mkdtemp(name);
    if (!made) std::abort();
    return std::string(made);
  }();
  return dir;
}

inline std::string writeFile(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = folder() + "/" + name;
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                static_cast<std::streamsize>(size));
  return path;
}

}  // namespace mhg::fuzz

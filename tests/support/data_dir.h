#pragma once
// Where the real datasets are: $MHG_DATA_DIR when set (a CI that keeps them elsewhere), else
// the folder CMake was given (MHG_DATA_DIR, default ../shared/data beside the checkout).
#include <cstdlib>
#include <filesystem>

namespace mhg::test {

inline std::filesystem::path dataDir() {
  const char* env = std::getenv("MHG_DATA_DIR");
  return env && *env ? std::filesystem::path(env) : std::filesystem::path(MHG_DATA_DIR);
}

}  // namespace mhg::test

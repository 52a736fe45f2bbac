find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
mhg_library(dataset
  SOURCES src/dnerf.cpp src/orbit_path.cpp
  DEPS mhg::imaging mhg::math
  PRIVATE_DEPS mhg::scene PkgConfig::STB nlohmann_json::nlohmann_json)

find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
mhg_library(imaging
  SOURCES src/camera.cpp src/orbit.cpp src/image.cpp src/png.cpp
  DEPS mhg::math
  PRIVATE_DEPS mhg::scene PkgConfig::STB)

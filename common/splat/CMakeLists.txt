find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
mhg_library(splat
  SOURCES src/camera.cpp src/orbit.cpp src/sh.cpp src/rasterizer.cpp src/differentiable.cpp src/image_io.cpp
  DEPS mhg::scene mhg::math Threads::Threads
  PRIVATE_DEPS PkgConfig::STB)

mhg_library(splat
  SOURCES src/sh.cpp src/rasterizer.cpp src/differentiable.cpp
  DEPS mhg::imaging mhg::scene mhg::math)
# The kernel files simd_instances.inc compiles are found by name from the source folder.
target_include_directories(mhg_splat PRIVATE src)

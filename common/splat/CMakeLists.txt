mhg_library(splat
  SOURCES src/sh.cpp src/rasterizer.cpp src/differentiable.cpp
  DEPS mhg::imaging mhg::scene mhg::math Threads::Threads)

mhg_library(scene SOURCES src/gaussian_cloud.cpp src/ply.cpp DEPS mhg::math)

mhg_library(math SOURCES src/so3.cpp src/se3.cpp src/parse.cpp src/simd.cpp src/half.cpp DEPS Eigen3::Eigen Threads::Threads)

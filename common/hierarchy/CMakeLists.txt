mhg_library(hierarchy
  SOURCES src/motion_tree.cpp src/dot.cpp src/controls.cpp src/node_network.cpp src/motion_engine.cpp
  DEPS mhg::math)

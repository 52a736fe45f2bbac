mhg_library(hierarchy
  SOURCES src/motion_tree.cpp src/controls.cpp src/node_network.cpp src/motion_engine.cpp
          src/motion_controller.cpp src/command_text.cpp
  DEPS mhg::math)

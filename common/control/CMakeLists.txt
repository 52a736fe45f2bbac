mhg_library(control
  SOURCES src/command_table.cpp src/command_text.cpp src/motion_controller.cpp src/journal.cpp
  DEPS mhg::hierarchy)

# The mhg.v1 messages <-> the motion model's types, both directions: shared by the server and
# the clients, so neither depends on the other.
mhg_library(wire
  SOURCES src/convert.cpp src/commands.cpp src/compact_frame.cpp src/delta_frame.cpp
  DEPS mhg::control mhg::hierarchy mhg::scene mhg::proto)

mhg_library(net
  SOURCES src/remote_scene.cpp src/rpc.cpp src/server_clock.cpp src/session.cpp
  DEPS mhg::control mhg::hierarchy mhg::scene mhg::proto
  PRIVATE_DEPS mhg::wire spdlog::spdlog)

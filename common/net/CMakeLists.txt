mhg_library(net
  SOURCES src/wire.cpp src/remote_scene.cpp src/rpc.cpp src/session.cpp
  DEPS mhg::hierarchy mhg::scene mhg::proto
  PRIVATE_DEPS spdlog::spdlog)

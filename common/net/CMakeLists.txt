mhg_library(net
  SOURCES src/channel.cpp src/remote_scene.cpp src/rpc.cpp src/security.cpp src/server_clock.cpp src/session.cpp
  DEPS mhg::control mhg::hierarchy mhg::scene mhg::tls mhg::proto
  PRIVATE_DEPS mhg::wire mhg::auth spdlog::spdlog)

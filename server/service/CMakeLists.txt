mhg_library(server_service
  SOURCES src/frame_scheduler.cpp src/gatekeeper.cpp src/client_limits.cpp src/state_broadcaster.cpp src/streams.cpp
          src/motion_service.cpp src/round_frame.cpp
          src/motion_server.cpp src/served_precision.cpp
  DEPS mhg::networks mhg::control mhg::hierarchy mhg::tls mhg::auth
  PRIVATE_DEPS mhg::wire mhg::proto gRPC::grpc++ gRPC::grpc++_reflection)

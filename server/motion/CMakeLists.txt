find_package(Torch REQUIRED)
mhg_library(server_motion
  SOURCES src/network_stack.cpp src/fit.cpp src/model_store.cpp
  DEPS mhg::bundle mhg::hierarchy
  PRIVATE_DEPS mhg::synth ${TORCH_LIBRARIES})
# LibTorch headers are large: parse them once.
target_precompile_headers(mhg_server_motion PRIVATE <torch/torch.h>)

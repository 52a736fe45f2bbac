# The node networks with LibTorch: the trainable stack, the networks.pt archive, fitting to a
# known motion, reading and writing whole bundles, and reading torch.save state_dicts (our own
# checked unpickler). Serving and training both link it.
find_package(Torch REQUIRED)
mhg_library(networks
  SOURCES src/network_stack.cpp src/hierarchy_motion.cpp src/archive.cpp src/model.cpp src/fit.cpp src/flatten.cpp src/built_in.cpp
          src/torch_pickle.cpp src/state_dict.cpp
  DEPS mhg::bundle mhg::hierarchy mhg::cli
  PRIVATE_DEPS mhg::synth ${TORCH_LIBRARIES})
# LibTorch headers are large: parse them once.
target_precompile_headers(mhg_networks PRIVATE <torch/torch.h>)

# The reconstruction pipeline (LibTorch): differentiable rasterizer binding, losses, the
# deformable-Gaussian model and its trainer.
find_package(Torch REQUIRED)
find_package(OpenMP REQUIRED)
mhg_library(train
  SOURCES src/rasterize.cpp src/losses.cpp
  DEPS mhg::splat mhg::dataset ${TORCH_LIBRARIES}
  PRIVATE_DEPS OpenMP::OpenMP_CXX)
target_precompile_headers(mhg_train PRIVATE <torch/torch.h>)

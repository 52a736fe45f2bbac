# The reconstruction pipeline (LibTorch): differentiable rasterizer binding, losses, the
# deformable-Gaussian model, its densification strategy, checkpoints, evaluation and trainer.
# Bundles are written through mhg::networks, the code mhg-server reads them with.
find_package(Torch REQUIRED)
find_package(OpenMP REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
mhg_library(train
  SOURCES src/rasterize.cpp src/losses.cpp src/ssim.cpp src/deform_model.cpp src/fused_deform_net.cpp src/profile.cpp src/gaussian_adam.cpp
          src/densification.cpp src/deform_checkpoint.cpp src/evaluation.cpp src/training_log.cpp src/curve_plot.cpp
          src/deform_trainer.cpp src/deformation_source.cpp src/hierarchy_losses.cpp src/rigid_parts.cpp src/part_tree.cpp src/part_motion.cpp src/hierarchy_init.cpp src/hierarchy_stages.cpp src/bundle_evaluation.cpp src/mask_parts.cpp src/mask_reassignment.cpp src/mask_term.cpp src/image_tensor.cpp src/memory.cpp src/staged_files.cpp src/stage_folder.cpp src/hierarchy_decompose.cpp src/refinement.cpp src/decomposition.cpp src/hierarchy_refine.cpp src/dgs_import.cpp
  DEPS mhg::splat mhg::dataset mhg::networks mhg::cluster ${TORCH_LIBRARIES}
  PRIVATE_DEPS mhg::cli OpenMP::OpenMP_CXX PkgConfig::STB nlohmann_json::nlohmann_json mhg::scene)
target_precompile_headers(mhg_train PRIVATE <torch/torch.h>)
target_include_directories(mhg_train PRIVATE src)  # deform_net_kernels.inc, by name (mhg/math/simd.h)

# One translation unit each: a precompiled header would not pay for itself (and the library's,
# built -fPIC, cannot serve -fPIE executables).
add_executable(mhg-train app/train_main.cpp)
target_link_libraries(mhg-train PRIVATE mhg::train CLI11::CLI11)
add_executable(mhg-eval app/eval_main.cpp)
target_link_libraries(mhg-eval PRIVATE mhg::train mhg::networks mhg::cluster mhg::cli mhg::scene CLI11::CLI11 nlohmann_json::nlohmann_json)

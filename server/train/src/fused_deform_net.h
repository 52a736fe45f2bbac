#pragma once
// The deformation network's forward and backward fused per block of 64 points: encodings,
// layers, ReLUs and heads computed in cache-resident buffers by one set of small matrix
// kernels (AVX2 + FMA where the CPU has them, 16-byte vectors otherwise), instead of a LibTorch
// operator per step. Equal to DeformNetImpl::forwardReference in value and in the weights'
// gradients; it gives no gradient to the positions (the trainer detaches them).
#include <torch/torch.h>

#include <vector>

#include "mhg/train/deform_model.h"

namespace mhg::train::detail {

// Whether the fused path can stand in for the reference one: float32 CPU positions that take
// no gradient.
bool fusedDeformApplies(const torch::Tensor& x);

// x (N, 3), `params` the network's parameters in DeformNetImpl's order (each layer's weight and
// bias, then the heads dxyz, drot, dscale): (N, 10), the three heads' outputs side by side.
torch::Tensor fusedDeformForward(const torch::Tensor& x, double t, const DeformNetConfig& config,
                                 const std::vector<torch::Tensor>& params);

}  // namespace mhg::train::detail

#pragma once
// Includes LibTorch: the networks library's own fitting and flattening only.
#include <torch/torch.h>

#include "mhg/cli/logger.h"
#include "mhg/networks/network_stack.h"

namespace mhg::networks {

// Trains `net` towards net(X) = Y: encoded inputs X [nodes, rows, inputDim], raw outputs
// Y [nodes, rows, kOutputDim], under a squared error that weighs the rotation vector 4x; Adam
// from `rate`, decaying to rate / 100 over `steps`, on up to `rowsPerStep` random rows a step.
void fitRows(NetworkStack& net, const torch::Tensor& X, const torch::Tensor& Y, int steps, double rate,
             int64_t rowsPerStep, const Logger& log);

}  // namespace mhg::networks

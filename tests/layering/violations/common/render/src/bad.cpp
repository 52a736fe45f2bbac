#include <torch/torch.h>  // no client links LibTorch

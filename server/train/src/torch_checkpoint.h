#pragma once
// A state_dict saved by PyTorch's torch.save (the zip archive of PyTorch 1.6 and later): the
// names and tensors, every tensor on the CPU whatever device the checkpoint was saved from.
// LibTorch 1.13's own torch::pickle_load cannot stand in: it asserts on an OrderedDict and
// moves cuda:0 storages to a device we lack.
#include <torch/torch.h>

#include <string>
#include <utility>
#include <vector>

namespace mhg::train::detail {

// Throws FormatError naming `path` and what is wrong (not a zip archive, a record missing or
// short, a tensor reaching past its storage, an unsupported type).
std::vector<std::pair<std::string, torch::Tensor>> readStateDict(const std::string& path);

}  // namespace mhg::train::detail

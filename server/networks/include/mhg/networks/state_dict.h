#pragma once
// A state_dict saved by PyTorch's torch.save (the zip archive of PyTorch 1.6 and later): the
// names and tensors, every tensor on the CPU whatever device the checkpoint was saved from.
// A torch::serialize::OutputArchive of tensors (a module archive) is read the same way, from
// its data.pkl, without LibTorch's module loader, which would compile the archive's code and
// trusts every length in its pickle.
// LibTorch 1.13's own torch::pickle_load cannot stand in: it asserts on an OrderedDict and
// moves cuda:0 storages to a device we lack.
#include <torch/torch.h>

#include <string>
#include <utility>
#include <vector>

namespace mhg::networks {

// Throws FormatError naming `path` and what is wrong (not a zip archive, a record missing or
// short, a tensor reaching past its storage, an unsupported type).
std::vector<std::pair<std::string, torch::Tensor>> readStateDict(const std::string& path);

}  // namespace mhg::networks

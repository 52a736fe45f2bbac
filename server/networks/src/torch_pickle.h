#pragma once
// The pickle inside a PyTorch checkpoint (the data.pkl record of torch.save's zip archive),
// read as far as a state_dict needs: protocol 2 (what torch.save writes), an OrderedDict (or
// the type-tagged dict of LibTorch's pickle_save, or the root module of a torch::serialize
// archive, whose attributes are its parameters) of names to tensors, each a view of a storage kept in its own record. A storage's device
// (cuda:0 in a GPU run's checkpoint) is read and ignored: every tensor is made on the CPU.
// Any other object, global or opcode is refused; the input is untrusted, so every length,
// index and stack operation is checked. No LibTorch in this file: mhg/networks/state_dict.h
// makes the tensors.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace mhg::networks::detail {

struct PickledStorage {
  std::string type;  // the storage class's name: FloatStorage, DoubleStorage, ...
  std::string key;   // its record is data/<key>
  int64_t elements = 0;
};

struct PickledTensor {
  PickledStorage storage;
  int64_t offset = 0;  // in elements
  std::vector<int64_t> sizes, strides;
};

// The state_dict pickled in `bytes`, in its order. Throws std::runtime_error saying what is
// wrong and at which byte.
std::vector<std::pair<std::string, PickledTensor>> unpickleStateDict(const std::string& bytes);

}  // namespace mhg::networks::detail

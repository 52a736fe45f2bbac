#include "mhg/networks/state_dict.h"

#include <caffe2/serialize/inline_container.h>

#include <cstring>
#include <map>

#include "mhg/scene/format_error.h"
#include "torch_pickle.h"

namespace mhg::networks {
namespace {

using detail::PickledTensor;
using detail::unpickleStateDict;

struct StorageType {
  torch::ScalarType scalar;
  int64_t bytes;
};

StorageType storageType(const std::string& path, const std::string& name) {
  static const std::map<std::string, StorageType> types{
      {"FloatStorage", {torch::kFloat32, 4}}, {"DoubleStorage", {torch::kFloat64, 8}},
      {"HalfStorage", {torch::kFloat16, 2}},  {"BFloat16Storage", {torch::kBFloat16, 2}},
      {"LongStorage", {torch::kInt64, 8}},    {"IntStorage", {torch::kInt32, 4}},
      {"ShortStorage", {torch::kInt16, 2}},   {"CharStorage", {torch::kInt8, 1}},
      {"ByteStorage", {torch::kUInt8, 1}},    {"BoolStorage", {torch::kBool, 1}}};
  const auto it = types.find(name);
  if (it == types.end()) throw FormatError(path, "holds a storage of type " + name + ", which is not supported");
  return it->second;
}

std::string recordText(caffe2::serialize::PyTorchStreamReader& reader, const std::string& name) {
  auto [data, size] = reader.getRecord(name);
  return std::string(static_cast<const char*>(data.get()), size);
}

}  // namespace

std::vector<std::pair<std::string, torch::Tensor>> readStateDict(const std::string& path) {
  try {
    caffe2::serialize::PyTorchStreamReader reader(path);
    if (reader.hasRecord("byteorder") && recordText(reader, "byteorder") != "little")
      throw FormatError(path, "was saved on a big-endian machine");
    if (!reader.hasRecord("data.pkl")) throw FormatError(path, "has no data.pkl record: not a torch.save archive");
    std::vector<std::pair<std::string, PickledTensor>> pickled;
    try {
      pickled = unpickleStateDict(recordText(reader, "data.pkl"));
    } catch (const std::runtime_error& e) {
      throw FormatError(path, e.what());
    }
    std::map<std::string, torch::Tensor> storages;
    std::vector<std::pair<std::string, torch::Tensor>> out;
    for (const auto& [name, p] : pickled) {
      const StorageType type = storageType(path, p.storage.type);
      torch::Tensor& storage = storages[p.storage.key];
      if (!storage.defined()) {
        const std::string record = "data/" + p.storage.key;
        if (!reader.hasRecord(record)) throw FormatError(path, "has no record " + record + " for '" + name + "'");
        auto [data, size] = reader.getRecord(record);
        // Compared by division: the element count is untrusted and could overflow a product.
        if (size % static_cast<size_t>(type.bytes) != 0 ||
            static_cast<int64_t>(size / static_cast<size_t>(type.bytes)) != p.storage.elements)
          throw FormatError(path, "record " + record + " holds " + std::to_string(size) + " bytes, not " +
                                      std::to_string(p.storage.elements) + " elements of " +
                                      std::to_string(type.bytes) + " bytes");
        storage = torch::empty({p.storage.elements}, torch::TensorOptions().dtype(type.scalar));
        std::memcpy(storage.data_ptr(), data.get(), size);
      } else if (storage.scalar_type() != type.scalar || storage.numel() != p.storage.elements) {
        throw FormatError(path, "'" + name + "' reads storage " + p.storage.key + " as another type or size");
      }
      // The view must stay inside its storage: offset + sum (size - 1) * stride < elements (in
      // 128 bits: the sizes are untrusted).
      __int128 last = p.offset;
      bool empty = false, bad = p.offset < 0;
      for (size_t d = 0; d < p.sizes.size(); ++d) {
        bad = bad || p.sizes[d] < 0 || p.strides[d] < 0;
        empty = empty || p.sizes[d] == 0;
        if (p.sizes[d] > 0) last += static_cast<__int128>(p.sizes[d] - 1) * p.strides[d];
      }
      if (bad || (!empty && last >= p.storage.elements))
        throw FormatError(path, "'" + name + "' reaches past the end of its storage");
      out.emplace_back(name, empty ? torch::empty(p.sizes, storage.options())
                                        : storage.as_strided(p.sizes, p.strides, p.offset).clone());
    }
    return out;
  } catch (const c10::Error& e) {
    throw FormatError(path, std::string("is not a PyTorch zip archive (torch.save of PyTorch 1.6 or later): ") +
                                e.what_without_backtrace());
  }
}

}  // namespace mhg::networks

#include "mhg/networks/model.h"

#include <filesystem>

#include "mhg/networks/archive.h"

namespace mhg::networks {
namespace fs = std::filesystem;

Model readModel(const std::string& dir) {
  Model m;
  m.bundle = readBundle(dir);
  m.networks =
      std::make_shared<NetworkBank>(readNetworks((fs::path(dir) / kBundleNetworks).string(), m.bundle.networkConfig,
                                                 m.bundle.normalization, m.bundle.tree.size()));
  return m;
}

void writeModel(const std::string& dir, const Model& m) {
  writeBundle(dir, m.bundle);
  writeNetworks((fs::path(dir) / kBundleNetworks).string(), *m.networks);
}

}  // namespace mhg::networks

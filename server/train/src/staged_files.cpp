#include "staged_files.h"

#include "mhg/scene/format_error.h"

namespace mhg::train {
namespace fs = std::filesystem;

namespace {
constexpr const char* kSuffix = ".tmp";
}

std::string StagedFiles::path(const std::string& name) {
  names_.push_back(name);
  return (dir_ / (name + kSuffix)).string();
}

void StagedFiles::commit() {
  for (const std::string& name : names_) {
    std::error_code ec;
    if (!fs::exists(dir_ / (name + kSuffix), ec)) throw FormatError((dir_ / name).string(), "was not written");
    fs::rename(dir_ / (name + kSuffix), dir_ / name, ec);
    if (ec) throw FormatError((dir_ / name).string(), "cannot be replaced: " + ec.message());
  }
  names_.clear();
}

void StagedFiles::removeStale(const fs::path& dir) {
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == kSuffix) fs::remove(e.path(), ec);
}

}  // namespace mhg::train

#include "stage_folder.h"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "mhg/scene/format_error.h"

namespace mhg::train {
namespace fs = std::filesystem;

bool keepFinished(const HierarchyOptions& o, const fs::path& folder) {
  if (!fs::exists(folder / kStageManifest)) return false;
  if (o.resume) return true;
  if (!o.overwrite)
    throw std::invalid_argument(folder.string() + " already holds a finished stage: --resume keeps it, --overwrite redoes it");
  return false;
}

int readProgress(const fs::path& folder, const std::string& key) {
  if (!fs::exists(folder / kProgress)) return -1;
  std::ifstream in(folder / kProgress);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains(key) || !j[key].is_number_integer() || j[key].get<int>() < 0)
    throw FormatError((folder / kProgress).string(), "has no integer \"" + key + "\"");
  return j[key].get<int>();
}

int hierarchyTimes(const HierarchyOptions& o) {
  return std::max(o.profile.initTimes, static_cast<int>(std::min<size_t>(trainingViews(o.data), 4096)));
}

void openStageFolder(const fs::path& folder) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw FormatError(folder.string(), "cannot create folder: " + ec.message());
  StagedFiles::removeStale(folder);
  fs::remove(folder / kStageManifest, ec);
}

void writeText(StagedFiles& files, const std::string& name, const std::string& text) {
  const std::string path = files.path(name);
  std::ofstream f(path, std::ios::binary);
  f << text;
  if (!f.flush()) throw FormatError(path, "cannot be written");
}

size_t trainingViews(const std::string& data) {
  const fs::path file = fs::path(data) / "transforms_train.json";
  std::ifstream in(file);
  if (!in) throw FormatError(file.string(), "cannot open (--data must be a D-NeRF dataset)");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("frames") || !j["frames"].is_array())
    throw FormatError(file.string(), "has no \"frames\" array");
  return j["frames"].size();
}

bool usesMasks(const HierarchyOptions& o) {
  return o.profile.useMasks && fs::is_directory(fs::path(o.data) / "masks" / "train");
}

}  // namespace mhg::train

#pragma once
// The files of one checkpoint, written as NAME.tmp and renamed into place only once every one
// of them is complete, in the order they were staged (model.json last): a process killed while
// saving leaves the previous checkpoint whole.
#include <filesystem>
#include <string>
#include <vector>

namespace mhg::train {

class StagedFiles {
 public:
  explicit StagedFiles(std::filesystem::path dir) : dir_(std::move(dir)) {}
  // Where to write `name` now.
  std::string path(const std::string& name);
  // Renames every staged file into place. Throws FormatError when one cannot be.
  void commit();
  // Removes what a killed save left behind.
  static void removeStale(const std::filesystem::path& dir);

 private:
  std::filesystem::path dir_;
  std::vector<std::string> names_;
};

}  // namespace mhg::train

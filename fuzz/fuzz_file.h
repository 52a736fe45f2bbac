#pragma once
// For readers that take a path: the input written to a file in this process's own folder,
// in memory (/dev/shm) where there is one: a disk write per input would cost more than the
// parse and make every fuzz run I/O-bound. The folder is removed when the process exits.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace mhg::fuzz {

class Folder {
 public:
  Folder() {
    struct stat shm {};
    path_ = stat("/dev/shm", &shm) == 0 && S_ISDIR(shm.st_mode) ? "/dev/shm" : "/tmp";
    path_ += "/mhg-fuzz-XXXXXX";
    if (!mkdtemp(path_.data())) std::abort();
  }
  ~Folder() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  Folder(const Folder&) = delete;
  Folder& operator=(const Folder&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

inline const std::string& folder() {
  static const Folder dir;
  return dir.path();
}

inline std::string writeFile(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = folder() + "/" + name;
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                static_cast<std::streamsize>(size));
  return path;
}

}  // namespace mhg::fuzz

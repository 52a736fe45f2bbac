#pragma once
#include <stdexcept>
#include <string>

namespace mhg {

// A file that cannot be read as what it claims to be. The message names the file and the problem.
class FormatError : public std::runtime_error {
 public:
  FormatError(const std::string& file, const std::string& problem)
      : std::runtime_error(file + ": " + problem) {}
};

}  // namespace mhg

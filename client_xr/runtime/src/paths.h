#pragma once
// XrPath atoms of one instance: well-formed path strings (the specification's "Path Names":
// '/'-separated elements of a-z 0-9 - _ ., no empty, "." or ".." element, shorter than
// XR_MAX_PATH_LENGTH) interned to numbers from 1.
#include <openxr/openxr.h>

#include <string>
#include <unordered_map>
#include <vector>

namespace mhg::xr {

bool wellFormedPath(const std::string& path);

class PathTable {
 public:
  XrPath intern(const std::string& path);           // path must be well formed
  XrPath find(const std::string& path) const;       // XR_NULL_PATH when not interned
  const std::string* name(XrPath path) const;       // nullptr when not a path of this table

 private:
  std::unordered_map<std::string, XrPath> ids_;
  std::vector<std::string> names_;  // names_[id - 1]
};

}  // namespace mhg::xr

#include "paths.h"

namespace mhg::xr {

bool wellFormedPath(const std::string& path) {
  if (path.size() < 2 || path.size() >= XR_MAX_PATH_LENGTH || path.front() != '/' || path.back() == '/') return false;
  size_t start = 1;
  while (start <= path.size()) {
    size_t end = path.find('/', start);
    if (end == std::string::npos) end = path.size();
    const std::string element = path.substr(start, end - start);
    if (element.empty() || element == "." || element == "..") return false;
    for (char c : element)
      if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_' || c == '.')) return false;
    start = end + 1;
  }
  return true;
}

XrPath PathTable::intern(const std::string& path) {
  auto [it, inserted] = ids_.emplace(path, XrPath(names_.size() + 1));
  if (inserted) names_.push_back(path);
  return it->second;
}

XrPath PathTable::find(const std::string& path) const {
  const auto it = ids_.find(path);
  return it == ids_.end() ? XR_NULL_PATH : it->second;
}

const std::string* PathTable::name(XrPath path) const {
  if (path == XR_NULL_PATH || path > names_.size()) return nullptr;
  return &names_[path - 1];
}

}  // namespace mhg::xr

#include "openxr.h"

#include <openxr/openxr_reflection.h>

namespace mhg::xr {

XrFailure::XrFailure(XrResult result, const std::string& what) : std::runtime_error(what), result_(result) {}

std::string resultName(XrResult result) {
  switch (result) {
#define MHG_XR_RESULT_CASE(name, value) \
  case name: return #name;
    XR_LIST_ENUM_XrResult(MHG_XR_RESULT_CASE)
#undef MHG_XR_RESULT_CASE
    default: return "XrResult " + std::to_string(static_cast<int>(result));
  }
}

XrResult check(XrResult result, const char* what) {
  if (XR_FAILED(result)) throw XrFailure(result, std::string(what) + " failed: " + resultName(result));
  return result;
}

}  // namespace mhg::xr

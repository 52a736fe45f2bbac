#pragma once
// OpenXR with its Vulkan and timespec platform parts, and how the VR client reports a failed
// call: an XrFailure naming the call and the result.
#include <vulkan/vulkan.h>
#include <time.h>
#define XR_USE_GRAPHICS_API_VULKAN 1
#define XR_USE_TIMESPEC 1
#include <openxr/openxr.h>
#include <openxr/openxr_platform.h>

#include <stdexcept>
#include <string>

namespace mhg::xr {

class XrFailure : public std::runtime_error {
 public:
  XrFailure(XrResult result, const std::string& what);
  XrResult result() const { return result_; }

 private:
  XrResult result_;
};

// The result's name (XR_ERROR_RUNTIME_UNAVAILABLE), or its number for one this build does not know.
std::string resultName(XrResult result);
// Throws XrFailure("what failed: XR_...") for a failed result; returns the result otherwise
// (XR_SESSION_LOSS_PENDING, XR_FRAME_DISCARDED... are successes a caller may look at).
XrResult check(XrResult result, const char* what);

// An extension function of `instance`.
template <class F>
F function(XrInstance instance, const char* name) {
  PFN_xrVoidFunction f = nullptr;
  check(xrGetInstanceProcAddr(instance, name, &f), name);
  return reinterpret_cast<F>(f);
}

}  // namespace mhg::xr

#pragma once
// The VR client's OpenXR instance and head-mounted system, the Vulkan instance and device
// made through XR_KHR_vulkan_enable2 (as hooks of the shared VulkanContext), and the clock
// mapping of XR_KHR_convert_timespec_time: XrTime to the steady clock (CLOCK_MONOTONIC).
#include <string>

#include "mhg/render/context.h"
#include "openxr.h"

namespace mhg::xr {

class Instance {
 public:
  // Throws XrFailure; XR_ERROR_RUNTIME_UNAVAILABLE when no runtime is installed or found.
  explicit Instance(const std::string& applicationName);
  ~Instance();
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  XrInstance handle() const { return instance_; }
  XrSystemId system() const { return system_; }
  const std::string& runtimeName() const { return runtimeName_; }
  const std::string& systemName() const { return systemName_; }

  // Asks for the head-mounted system again (after a session was lost); false while the
  // runtime has none (XR_ERROR_FORM_FACTOR_UNAVAILABLE).
  bool findSystem();
  // Context options whose hooks let the runtime make the Vulkan instance and device and
  // name the physical device, as XR_KHR_vulkan_enable2 asks (its graphics requirements are
  // queried first, as the extension requires).
  render::ContextOptions vulkanOptions(bool validation) const;

  // XrTime and steady-clock seconds (mhg::steadySeconds), both ways.
  double toSteady(XrTime time) const;
  XrTime fromSteady(double seconds) const;

 private:
  XrInstance instance_ = XR_NULL_HANDLE;
  XrSystemId system_ = XR_NULL_SYSTEM_ID;
  std::string runtimeName_, systemName_;
  PFN_xrConvertTimeToTimespecTimeKHR toTimespec_ = nullptr;
  PFN_xrConvertTimespecTimeToTimeKHR fromTimespec_ = nullptr;
};

}  // namespace mhg::xr

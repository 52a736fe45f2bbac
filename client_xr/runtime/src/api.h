#pragma once
// Every OpenXR function the runtime implements, by group. Each is declared with its PFN type,
// so a definition that strays from the specification's signature does not compile.
#include <type_traits>

#include "runtime.h"

// Resolvable without an instance.
#define MHG_XR_GLOBAL_FUNCTIONS(X) \
  X(EnumerateApiLayerProperties)   \
  X(EnumerateInstanceExtensionProperties) X(CreateInstance) X(GetInstanceProcAddr)

#define MHG_XR_CORE_FUNCTIONS(X)                                                                                 \
  X(DestroyInstance) X(GetInstanceProperties) X(PollEvent) X(ResultToString) X(StructureTypeToString) X(GetSystem) \
  X(GetSystemProperties) X(EnumerateEnvironmentBlendModes) X(CreateSession) X(DestroySession)                    \
  X(EnumerateReferenceSpaces) X(CreateReferenceSpace) X(GetReferenceSpaceBoundsRect) X(CreateActionSpace)         \
  X(LocateSpace) X(DestroySpace) X(EnumerateViewConfigurations) X(GetViewConfigurationProperties)                 \
  X(EnumerateViewConfigurationViews) X(EnumerateSwapchainFormats) X(CreateSwapchain) X(DestroySwapchain)          \
  X(EnumerateSwapchainImages) X(AcquireSwapchainImage) X(WaitSwapchainImage) X(ReleaseSwapchainImage)             \
  X(BeginSession) X(EndSession) X(RequestExitSession) X(WaitFrame) X(BeginFrame) X(EndFrame) X(LocateViews)        \
  X(StringToPath) X(PathToString) X(CreateActionSet) X(DestroyActionSet) X(CreateAction) X(DestroyAction)          \
  X(SuggestInteractionProfileBindings) X(AttachSessionActionSets) X(GetCurrentInteractionProfile)                 \
  X(GetActionStateBoolean) X(GetActionStateFloat) X(GetActionStateVector2f) X(GetActionStatePose) X(SyncActions)  \
  X(EnumerateBoundSourcesForAction) X(GetInputSourceLocalizedName) X(ApplyHapticFeedback) X(StopHapticFeedback)

#define MHG_XR_VULKAN_ENABLE2_FUNCTIONS(X) \
  X(CreateVulkanInstanceKHR) X(CreateVulkanDeviceKHR) X(GetVulkanGraphicsDevice2KHR) X(GetVulkanGraphicsRequirements2KHR)

#define MHG_XR_CONVERT_TIMESPEC_FUNCTIONS(X) X(ConvertTimespecTimeToTimeKHR) X(ConvertTimeToTimespecTimeKHR)

namespace mhg::xr::api {

#define MHG_XR_DECLARE(name) std::remove_pointer_t<PFN_xr##name> name;
MHG_XR_GLOBAL_FUNCTIONS(MHG_XR_DECLARE)
MHG_XR_CORE_FUNCTIONS(MHG_XR_DECLARE)
MHG_XR_VULKAN_ENABLE2_FUNCTIONS(MHG_XR_DECLARE)
MHG_XR_CONVERT_TIMESPEC_FUNCTIONS(MHG_XR_DECLARE)
#undef MHG_XR_DECLARE

}  // namespace mhg::xr::api

namespace mhg::xr {

// The API lock, for the calls that take it for their whole body.
inline std::unique_lock<std::mutex> lockApi() { return std::unique_lock<std::mutex>(runtime().mutex); }

// The instance behind a handle, or nullptr.
inline Instance* findInstance(XrInstance h) { return runtime().instances.get(h); }
inline Session* findSession(XrSession h) { return runtime().sessions.get(h); }

// Checks that a struct pointer is there and of its type.
template <class T>
bool typed(const T* p, XrStructureType type) {
  return p && p->type == type;
}

}  // namespace mhg::xr

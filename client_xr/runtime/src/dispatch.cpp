// xrGetInstanceProcAddr: the table of every function the runtime implements. Each entry goes
// through `Counted`, which counts error results for the stats and turns an escaped exception
// into XR_ERROR_RUNTIME_FAILURE (none may cross into the application).
#include <cstring>
#include <exception>
#include <new>

#include "api.h"

namespace mhg::xr {
namespace {

#define MHG_XR_NAME(name) constexpr char kName##name[] = "xr" #name;
MHG_XR_GLOBAL_FUNCTIONS(MHG_XR_NAME)
MHG_XR_CORE_FUNCTIONS(MHG_XR_NAME)
MHG_XR_VULKAN_ENABLE2_FUNCTIONS(MHG_XR_NAME)
MHG_XR_CONVERT_TIMESPEC_FUNCTIONS(MHG_XR_NAME)
#undef MHG_XR_NAME

template <auto Fn, const char* Name>
struct Counted;
template <class... Args, XrResult (*Fn)(Args...), const char* Name>
struct Counted<Fn, Name> {
  static XrResult XRAPI_CALL call(Args... args) {
    XrResult r;
    try {
      r = Fn(args...);
    } catch (const std::bad_alloc&) {
      r = XR_ERROR_OUT_OF_MEMORY;
    } catch (const std::exception& e) {
      logError(std::string("internal error: ") + e.what());
      r = XR_ERROR_RUNTIME_FAILURE;
    }
    // The loader asks for every function name it knows: those answers are not errors of use.
    if (XR_FAILED(r) && Name != kNameGetInstanceProcAddr) {
      ++runtime().errorsReturned;
      if (traceErrors()) logError(std::string(Name) + " returned " + resultName(r));
    }
    return r;
  }
};

enum class Group { Global, Core, VulkanEnable2, ConvertTimespec };

struct Entry {
  const char* name;
  PFN_xrVoidFunction fn;
  Group group;
};


#define MHG_XR_ROW(name, group) \
  {kName##name, reinterpret_cast<PFN_xrVoidFunction>(&Counted<&api::name, kName##name>::call), group},
#define MHG_XR_GLOBAL_ROW(name) MHG_XR_ROW(name, Group::Global)
#define MHG_XR_CORE_ROW(name) MHG_XR_ROW(name, Group::Core)
#define MHG_XR_VULKAN_ROW(name) MHG_XR_ROW(name, Group::VulkanEnable2)
#define MHG_XR_TIMESPEC_ROW(name) MHG_XR_ROW(name, Group::ConvertTimespec)
const Entry kTable[] = {MHG_XR_GLOBAL_FUNCTIONS(MHG_XR_GLOBAL_ROW) MHG_XR_CORE_FUNCTIONS(MHG_XR_CORE_ROW)
                            MHG_XR_VULKAN_ENABLE2_FUNCTIONS(MHG_XR_VULKAN_ROW)
                                MHG_XR_CONVERT_TIMESPEC_FUNCTIONS(MHG_XR_TIMESPEC_ROW)};

}  // namespace

XrResult api::GetInstanceProcAddr(XrInstance instance, const char* name, PFN_xrVoidFunction* function) {
  if (!function) return XR_ERROR_VALIDATION_FAILURE;
  *function = nullptr;
  if (!name) return XR_ERROR_VALIDATION_FAILURE;
  auto lock = lockApi();
  const Instance* in = nullptr;
  if (instance != XR_NULL_HANDLE && !(in = findInstance(instance))) return XR_ERROR_HANDLE_INVALID;
  for (const Entry& e : kTable) {
    if (std::strcmp(e.name, name) != 0) continue;
    const bool allowed = e.group == Group::Global ||
                         (in && (e.group == Group::Core || (e.group == Group::VulkanEnable2 && in->vulkanEnable2) ||
                                 (e.group == Group::ConvertTimespec && in->convertTimespec)));
    if (!allowed) return XR_ERROR_FUNCTION_UNSUPPORTED;
    *function = e.fn;
    return XR_SUCCESS;
  }
  return XR_ERROR_FUNCTION_UNSUPPORTED;
}

PFN_xrGetInstanceProcAddr getInstanceProcAddr() {
  return &Counted<&api::GetInstanceProcAddr, kNameGetInstanceProcAddr>::call;
}

}  // namespace mhg::xr

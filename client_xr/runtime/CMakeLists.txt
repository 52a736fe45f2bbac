# mhg-xr-headless: an OpenXR 1.0 runtime loaded by the real loader through
# mhg_xr_runtime.json (XR_RUNTIME_JSON). Its logic is a static library that tests link;
# the module exports only xrNegotiateLoaderRuntimeInterface and links no OpenXR loader.
# Vulkan is reached only through the application's vkGetInstanceProcAddr: headers, no libvulkan.
find_path(OPENXR_INCLUDE_DIR openxr/openxr.h REQUIRED)
find_package(Vulkan REQUIRED)

mhg_library(xr_runtime
  SOURCES src/settings.cpp src/script.cpp src/frame_clock.cpp src/paths.cpp src/interaction_profiles.cpp
          src/runtime.cpp src/dispatch.cpp src/instance_api.cpp src/session_api.cpp src/frame_api.cpp
          src/space_api.cpp src/action_api.cpp src/vulkan_api.cpp src/vulkan_images.cpp
          src/swapchain_api.cpp src/capture.cpp src/stats.cpp
  DEPS mhg::math
  PRIVATE_DEPS mhg::imaging nlohmann_json::nlohmann_json)
target_include_directories(mhg_xr_runtime PUBLIC ${OPENXR_INCLUDE_DIR} PRIVATE src)
target_link_libraries(mhg_xr_runtime PUBLIC Vulkan::Headers Threads::Threads)
target_compile_definitions(mhg_xr_runtime PUBLIC XR_USE_GRAPHICS_API_VULKAN XR_USE_TIMESPEC)
target_compile_options(mhg_xr_runtime PRIVATE -Wno-missing-field-initializers)

add_library(mhg_xr_runtime_module MODULE src/negotiate.cpp)
target_link_libraries(mhg_xr_runtime_module PRIVATE mhg_xr_runtime)
target_include_directories(mhg_xr_runtime_module PRIVATE src)
set_target_properties(mhg_xr_runtime_module PROPERTIES OUTPUT_NAME mhg_xr_runtime
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_options(mhg_xr_runtime_module PRIVATE
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/src/exports.map -Wl,--no-undefined)
set_property(TARGET mhg_xr_runtime_module APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/exports.map)
# The manifest beside the library; the loader resolves the relative path against the
# manifest's own (real) path.
configure_file(mhg_xr_runtime.json.in ${CMAKE_CURRENT_BINARY_DIR}/mhg_xr_runtime.json @ONLY)
set(MHG_XR_RUNTIME_JSON ${CMAKE_CURRENT_BINARY_DIR}/mhg_xr_runtime.json CACHE INTERNAL "")

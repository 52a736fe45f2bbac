# The VR side: mhg-xr, the VR client, and a headless OpenXR runtime (for machines without a
# headset, and for tests).
add_subdirectory(runtime)

find_package(PkgConfig REQUIRED)
pkg_check_modules(OPENXR REQUIRED IMPORTED_TARGET openxr)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)

# The client's logic without main(), so tests can link it.
add_library(mhg_xr_client STATIC src/openxr.cpp src/xr_instance.cpp src/controllers.cpp src/eye_swapchain.cpp
            src/stage_view.cpp src/interaction.cpp src/edit_sender.cpp src/overlay.cpp src/frame_log.cpp
            src/xr_client.cpp)
target_include_directories(mhg_xr_client PUBLIC src)
target_link_libraries(mhg_xr_client PUBLIC mhg::viewer mhg::control PkgConfig::OPENXR PRIVATE PkgConfig::IMGUI spdlog::spdlog)
target_compile_options(mhg_xr_client PRIVATE -Wall -Wextra -Wno-missing-field-initializers)

add_executable(mhg-xr src/main.cpp)
target_link_libraries(mhg-xr PRIVATE mhg_xr_client CLI11::CLI11 spdlog::spdlog)
target_compile_definitions(mhg-xr PRIVATE MHG_XR_HEADLESS_MANIFEST="${MHG_XR_RUNTIME_JSON}")
target_compile_options(mhg-xr PRIVATE -Wall -Wextra)
# The headless runtime is what mhg-xr runs on without a headset.
add_dependencies(mhg-xr mhg_xr_runtime_module)

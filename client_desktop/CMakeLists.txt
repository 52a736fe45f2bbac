# mhg-desktop: the desktop client (GLFW window + ImGui panel, or headless PNG frames).
find_package(glfw3 3.3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)

# The client's logic without the window, so tests can link it.
add_library(mhg_desktop STATIC src/command_script.cpp src/view_options.cpp src/headless.cpp)
target_include_directories(mhg_desktop PUBLIC src)
target_link_libraries(mhg_desktop PUBLIC mhg::viewer mhg::control PRIVATE spdlog::spdlog)
target_compile_options(mhg_desktop PRIVATE -Wall -Wextra)

add_executable(mhg-desktop src/main.cpp src/window_app.cpp src/panel.cpp)
target_link_libraries(mhg-desktop PRIVATE mhg_desktop glfw PkgConfig::IMGUI CLI11::CLI11 spdlog::spdlog)
target_compile_options(mhg-desktop PRIVATE -Wall -Wextra -Wno-missing-field-initializers)

# The Vulkan splat renderer shared by the desktop and XR clients. Shaders are compiled to
# SPIR-V by glslc at build time and embedded in the library.
find_package(Vulkan REQUIRED)
find_program(GLSLC glslc REQUIRED)

set(SHADER_DIR ${CMAKE_CURRENT_SOURCE_DIR}/shaders)
set(SHADER_OUT ${CMAKE_CURRENT_BINARY_DIR}/shaders)
file(MAKE_DIRECTORY ${SHADER_OUT})
set(SHADER_INCLUDES ${SHADER_DIR}/common.glsl ${SHADER_DIR}/sh.glsl)
set(SHADER_OUTPUTS)
foreach(shader transform.comp project.comp radix_histogram.comp radix_scan.comp radix_scatter.comp pick.comp
               splat.vert splat.frag fullscreen.vert composite.frag)
  add_custom_command(
    OUTPUT ${SHADER_OUT}/${shader}.inc
    COMMAND ${GLSLC} --target-env=vulkan1.1 -O -Werror -mfmt=c -I ${SHADER_DIR} ${SHADER_DIR}/${shader}
            -o ${SHADER_OUT}/${shader}.inc
    DEPENDS ${SHADER_DIR}/${shader} ${SHADER_INCLUDES}
    COMMENT "glslc ${shader}")
  list(APPEND SHADER_OUTPUTS ${SHADER_OUT}/${shader}.inc)
endforeach()

mhg_library(render
  SOURCES src/vk_check.cpp src/vk_handle.cpp src/context.cpp src/resources.cpp src/shaders.cpp ${SHADER_OUTPUTS}
          src/pipelines.cpp src/splat_target.cpp src/splat_renderer.cpp src/compositor.cpp src/presenter.cpp
  DEPS mhg::splat mhg::scene mhg::math Vulkan::Vulkan
  PRIVATE_DEPS spdlog::spdlog)
target_include_directories(mhg_render PRIVATE ${SHADER_OUT})
# Vulkan structs are zero-initialised with only sType named ({VK_STRUCTURE_TYPE_...}).
target_compile_options(mhg_render PRIVATE -Wno-missing-field-initializers)

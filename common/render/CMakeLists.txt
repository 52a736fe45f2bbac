# The Vulkan splat renderer shared by the desktop and XR clients. Shaders are compiled to
# SPIR-V by glslc at build time and embedded in the library.
find_package(Vulkan REQUIRED)
find_program(GLSLC glslc REQUIRED)

set(SHADER_DIR ${CMAKE_CURRENT_SOURCE_DIR}/shaders)
set(SHADER_OUT ${CMAKE_CURRENT_BINARY_DIR}/shaders)
file(MAKE_DIRECTORY ${SHADER_OUT})
set(SHADER_INCLUDES ${SHADER_DIR}/common.glsl ${SHADER_DIR}/sh.glsl)
set(SHADER_OUTPUTS)
# mhg_shader(<output> <source> [defines...]): glslc <source> into shaders/<output>.inc.
function(mhg_shader output source)
  list(TRANSFORM ARGN PREPEND -D OUTPUT_VARIABLE defines)
  add_custom_command(
    OUTPUT ${SHADER_OUT}/${output}.inc
    COMMAND ${GLSLC} --target-env=vulkan1.1 -O -Werror -mfmt=c ${defines} -I ${SHADER_DIR} ${SHADER_DIR}/${source}
            -o ${SHADER_OUT}/${output}.inc
    DEPENDS ${SHADER_DIR}/${source} ${SHADER_INCLUDES}
    COMMENT "glslc ${output}")
  set(SHADER_OUTPUTS ${SHADER_OUTPUTS} ${SHADER_OUT}/${output}.inc PARENT_SCOPE)
endfunction()
foreach(shader transform.comp project.comp radix_histogram.comp radix_scan.comp radix_scatter.comp pick.comp
               splat_gather.comp tile_bin.comp raster.comp splat.vert splat.frag fullscreen.vert composite.frag)
  mhg_shader(${shader} ${shader})
endforeach()
mhg_shader(tile_fill.comp tile_bin.comp TILE_FILL)
mhg_shader(tile_scan.comp radix_scan.comp TILE_SCAN)
mhg_shader(tile_run_sums.comp tile_runs.comp RUN_SUMS)
mhg_shader(tile_run_offsets.comp tile_runs.comp)
mhg_shader(project_texels.comp project.comp TEXEL_READS)
mhg_shader(project_texels_subgroup.comp project.comp TEXEL_READS SUBGROUP_COUNTS)
mhg_shader(radix_serial.comp radix_serial.comp)
mhg_shader(radix_serial_scatter.comp radix_serial.comp SCATTER)

mhg_library(render
  SOURCES src/vk_check.cpp src/vk_handle.cpp src/context.cpp src/resources.cpp src/shaders.cpp ${SHADER_OUTPUTS}
          src/pipelines.cpp src/splat_target.cpp src/splat_renderer.cpp src/tile_raster.cpp src/compositor.cpp
          src/presenter.cpp src/host_allocator.cpp
  DEPS mhg::splat mhg::scene mhg::math Vulkan::Vulkan
  PRIVATE_DEPS spdlog::spdlog)
target_include_directories(mhg_render PRIVATE ${SHADER_OUT})
# Vulkan structs are zero-initialised with only sType named ({VK_STRUCTURE_TYPE_...}).
target_compile_options(mhg_render PRIVATE -Wno-missing-field-initializers)

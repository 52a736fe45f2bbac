# mhg_library(NAME SOURCES... [DEPS ...]): one library per component folder,
# public headers under <folder>/include/mhg/<name>/.
function(mhg_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(mhg_${name} STATIC ${ARG_SOURCES})
  add_library(mhg::${name} ALIAS mhg_${name})
  target_include_directories(mhg_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(mhg_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_options(mhg_${name} PRIVATE -Wall -Wextra)
endfunction()

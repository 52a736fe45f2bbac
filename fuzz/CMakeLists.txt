# libFuzzer harnesses, one per parser of untrusted input (MHG_FUZZ=ON, clang; everything is
# built with AddressSanitizer and UndefinedBehaviorSanitizer). Seed corpora: fuzz/corpus/NAME.
function(mhg_fuzzer name)
  add_executable(${name}_fuzz ${name}_fuzz.cpp)
  target_link_libraries(${name}_fuzz PRIVATE ${ARGN})
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  list(APPEND MHG_FUZZERS ${name})
  set(MHG_FUZZERS ${MHG_FUZZERS} PARENT_SCOPE)
endfunction()

mhg_fuzzer(ply mhg::scene)
mhg_fuzzer(bundle_json mhg::bundle)
mhg_fuzzer(dnerf_json mhg::dataset mhg::scene)
mhg_fuzzer(command_text mhg::control)
mhg_fuzzer(wire mhg::wire mhg::proto)
mhg_fuzzer(auth_file mhg::auth)
mhg_fuzzer(journal mhg::control)
mhg_fuzzer(networks mhg::networks)

# A short bounded run of each, from a copy of its seed corpus (the fuzzer adds to the copy).
set(MHG_FUZZ_SECONDS 30 CACHE STRING "seconds each harness runs under ctest")
foreach(name IN LISTS MHG_FUZZERS)
  add_test(NAME fuzz.${name}
           COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:${name}_fuzz> -DSEEDS=${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work/${name} -DSECONDS=${MHG_FUZZ_SECONDS}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 600)
endforeach()

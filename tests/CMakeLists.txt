find_package(GTest REQUIRED)
include(GoogleTest)

# The layering of cmake/MhgLayers.cmake: every include of the tree keeps to it, and the check
# names what breaks it (a small tree of violations).
add_test(NAME layering.IncludesKeepToTheLayers
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake)
add_test(NAME layering.ViolationsAreNamed
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/layering/violations
                 -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake)
set_tests_properties(layering.ViolationsAreNamed PROPERTIES
  PASS_REGULAR_EXPRESSION "server/service/src/bad.cpp: includes mhg/train/.*common/render/src/bad.cpp: includes torch|common/render/src/bad.cpp: includes torch.*server/service/src/bad.cpp: includes mhg/train")

add_executable(mhg_unit_tests
  unit/so3_test.cpp
  unit/half_test.cpp
  unit/ply_test.cpp
  unit/motion_tree_test.cpp
  unit/composition_test.cpp
  unit/controls_test.cpp
  unit/synth_test.cpp
  unit/bundle_test.cpp
  unit/wire_test.cpp
  unit/compact_frame_test.cpp
  unit/delta_frame_test.cpp
  unit/node_network_test.cpp
  unit/splat_test.cpp
  unit/command_text_test.cpp
  unit/journal_test.cpp
  unit/dataset_test.cpp
  unit/differentiable_test.cpp
  unit/progress_bar_test.cpp
  unit/command_table_test.cpp
  unit/hdbscan_test.cpp
  unit/dot_test.cpp
  unit/matching_test.cpp
  unit/server_clock_test.cpp
  unit/auth_test.cpp)
target_link_libraries(mhg_unit_tests PRIVATE mhg::cli mhg::cluster mhg::synth mhg::bundle mhg::net mhg::wire mhg::splat mhg::dataset mhg::auth mhg::tls GTest::gtest_main)
target_compile_definitions(mhg_unit_tests PRIVATE MHG_DATA_DIR="${MHG_DATA_DIR}")
gtest_discover_tests(mhg_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# The push scheduler, the state fan-out and the served precision, white-box (the first two's
# headers are private to server/service).
if(MHG_BUILD_SERVER)
  add_executable(mhg_scheduler_tests unit/frame_scheduler_test.cpp unit/latest_writer_test.cpp
                                     unit/state_broadcaster_test.cpp unit/limits_test.cpp
                                     unit/served_precision_test.cpp)
  target_link_libraries(mhg_scheduler_tests PRIVATE mhg::server_service mhg::wire mhg::proto mhg::splat gRPC::grpc++
                                            GTest::gtest_main)
  target_include_directories(mhg_scheduler_tests PRIVATE ${PROJECT_SOURCE_DIR}/server/service/src)
  gtest_discover_tests(mhg_scheduler_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit TIMEOUT 60)
endif()

# ---- the Vulkan renderer against the reference (lavapipe in CI) ----
if(MHG_BUILD_CLIENTS)
  add_executable(mhg_render_tests render/renderer_test.cpp)
  target_link_libraries(mhg_render_tests PRIVATE mhg::render mhg::synth GTest::gtest_main)
  gtest_discover_tests(mhg_render_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS render TIMEOUT 300)
endif()

# ---- tools without a server ----
add_executable(mhg_synth_tool_tests integration/synth_tool_test.cpp)
target_link_libraries(mhg_synth_tool_tests PRIVATE mhg::synth mhg::dataset mhg::bundle nlohmann_json::nlohmann_json
                      GTest::gtest_main Threads::Threads)
target_compile_definitions(mhg_synth_tool_tests PRIVATE MHG_SYNTH_BIN="$<TARGET_FILE:mhg-synth>")
add_dependencies(mhg_synth_tool_tests mhg-synth)
gtest_discover_tests(mhg_synth_tool_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 300)

# ---- integration tests over loopback ----
set(TEST_PROTO_GEN ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${TEST_PROTO_GEN})
set(TEST_PROTO_FILES)
foreach(name reflection)
  list(APPEND TEST_PROTO_FILES ${TEST_PROTO_GEN}/${name}.pb.cc ${TEST_PROTO_GEN}/${name}.grpc.pb.cc)
  add_custom_command(
    OUTPUT ${TEST_PROTO_GEN}/${name}.pb.cc ${TEST_PROTO_GEN}/${name}.pb.h
           ${TEST_PROTO_GEN}/${name}.grpc.pb.cc ${TEST_PROTO_GEN}/${name}.grpc.pb.h
    COMMAND protobuf::protoc --proto_path=${CMAKE_CURRENT_SOURCE_DIR}/proto --cpp_out=${TEST_PROTO_GEN}
            --grpc_out=${TEST_PROTO_GEN} --plugin=protoc-gen-grpc=${GRPC_CPP_PLUGIN}
            ${CMAKE_CURRENT_SOURCE_DIR}/proto/${name}.proto
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/proto/${name}.proto)
endforeach()
add_library(mhg_test_proto STATIC ${TEST_PROTO_FILES})
target_include_directories(mhg_test_proto PUBLIC ${TEST_PROTO_GEN})
target_link_libraries(mhg_test_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)

if(MHG_BUILD_SERVER)
  find_package(Torch REQUIRED)
  add_executable(mhg_network_tests networks/networks_test.cpp networks/hierarchy_motion_test.cpp networks/flatten_test.cpp)
  target_link_libraries(mhg_network_tests PRIVATE mhg::networks ${TORCH_LIBRARIES} GTest::gtest_main)
  target_compile_definitions(mhg_network_tests PRIVATE MHG_FIXTURES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
  target_precompile_headers(mhg_network_tests PRIVATE <torch/torch.h>)
  gtest_discover_tests(mhg_network_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit TIMEOUT 300)

  add_executable(mhg_train_tests train/rasterize_test.cpp train/deform_train_test.cpp train/deform_net_test.cpp
                 train/profile_test.cpp train/curve_plot_test.cpp train/deformation_source_test.cpp
                 train/hierarchy_losses_test.cpp train/rigid_parts_test.cpp train/hierarchy_init_test.cpp
                 train/refinement_test.cpp train/dgs_import_test.cpp train/mask_reassignment_test.cpp
                 train/bundle_evaluation_test.cpp)
  target_link_libraries(mhg_train_tests PRIVATE mhg::train mhg::synth ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json GTest::gtest_main)
  target_include_directories(mhg_train_tests PRIVATE ${PROJECT_SOURCE_DIR}/server/train/src
                             ${PROJECT_SOURCE_DIR}/server/networks/src)  # torch_pickle.h
  target_compile_definitions(mhg_train_tests PRIVATE MHG_SYNTH_BIN="$<TARGET_FILE:mhg-synth>"
                             MHG_FIXTURES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
  add_dependencies(mhg_train_tests mhg-synth)
  target_precompile_headers(mhg_train_tests PRIVATE <torch/torch.h>)
  gtest_discover_tests(mhg_train_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit TIMEOUT 600)

  add_executable(mhg_train_tools_tests integration/train_tools_test.cpp)
  target_link_libraries(mhg_train_tools_tests PRIVATE mhg::splat mhg::dataset nlohmann_json::nlohmann_json GTest::gtest_main Threads::Threads)
  target_compile_definitions(mhg_train_tools_tests PRIVATE MHG_TRAIN_BIN="$<TARGET_FILE:mhg-train>"
                             MHG_EVAL_BIN="$<TARGET_FILE:mhg-eval>" MHG_SYNTH_BIN="$<TARGET_FILE:mhg-synth>"
                             MHG_DATA_DIR="${MHG_DATA_DIR}" MHG_FIXTURES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
  add_dependencies(mhg_train_tools_tests mhg-train mhg-eval mhg-synth)
  gtest_discover_tests(mhg_train_tools_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 900)

  add_executable(mhg_hierarchy_pipeline_tests integration/hierarchy_pipeline_test.cpp)
  target_link_libraries(mhg_hierarchy_pipeline_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main Threads::Threads)
  target_compile_definitions(mhg_hierarchy_pipeline_tests PRIVATE MHG_TRAIN_BIN="$<TARGET_FILE:mhg-train>"
                             MHG_EVAL_BIN="$<TARGET_FILE:mhg-eval>" MHG_SYNTH_BIN="$<TARGET_FILE:mhg-synth>"
                             MHG_SERVER_BIN="$<TARGET_FILE:mhg-server>" MHG_CTL_BIN="$<TARGET_FILE:mhg-ctl>")
  add_dependencies(mhg_hierarchy_pipeline_tests mhg-train mhg-eval mhg-synth mhg-server mhg-ctl)
  gtest_discover_tests(mhg_hierarchy_pipeline_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 900)

  # Fitted built-in scenes shared by the integration tests of one ctest run, inside the
  # build tree; created fresh before them and removed after.
  set(TEST_CACHE ${CMAKE_CURRENT_BINARY_DIR}/test-cache)
  add_test(NAME prepare_test_cache COMMAND ${CMAKE_COMMAND} -E rm -rf ${TEST_CACHE})
  add_test(NAME remove_test_cache COMMAND ${CMAKE_COMMAND} -E rm -rf ${TEST_CACHE})
  set_tests_properties(prepare_test_cache PROPERTIES FIXTURES_SETUP test_cache)
  set_tests_properties(remove_test_cache PROPERTIES FIXTURES_CLEANUP test_cache)

  set(INTEGRATION_DEFS MHG_SERVER_BIN="$<TARGET_FILE:mhg-server>" MHG_CTL_BIN="$<TARGET_FILE:mhg-ctl>"
      MHG_RENDER_BIN="$<TARGET_FILE:mhg-render>"
      MHG_TEST_CACHE_DIR="${TEST_CACHE}" MHG_PYTHON="${MHG_PYTHON}" MHG_PYTHON_STUBS="${CMAKE_BINARY_DIR}/python"
      MHG_PYTHON_EXAMPLE="${PROJECT_SOURCE_DIR}/tools/python/mhg_example.py" MHG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  foreach(t server tools session command_table security deploy)
    add_executable(mhg_${t}_tests integration/${t}_test.cpp)
    target_link_libraries(mhg_${t}_tests PRIVATE mhg::net mhg::wire mhg_test_proto nlohmann_json::nlohmann_json
                          GTest::gtest_main Threads::Threads)
    target_compile_definitions(mhg_${t}_tests PRIVATE ${INTEGRATION_DEFS})
    add_dependencies(mhg_${t}_tests mhg-server mhg-ctl mhg-render)
    gtest_discover_tests(mhg_${t}_tests DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 600 FIXTURES_REQUIRED test_cache)
  endforeach()
  add_dependencies(mhg_tools_tests mhg_python_stubs)
  if(MHG_BUILD_CLIENTS)
    add_executable(mhg_desktop_tests integration/desktop_test.cpp)
    target_link_libraries(mhg_desktop_tests PRIVATE mhg_desktop mhg::wire mhg::splat mhg::auth GTest::gtest_main Threads::Threads)
    target_compile_definitions(mhg_desktop_tests PRIVATE ${INTEGRATION_DEFS} MHG_DESKTOP_BIN="$<TARGET_FILE:mhg-desktop>")
    add_dependencies(mhg_desktop_tests mhg-server mhg-desktop)
    gtest_discover_tests(mhg_desktop_tests DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 600 FIXTURES_REQUIRED test_cache)
  endif()
endif()

# ---- benchmarks (run by hand; figures go to docs/BENCHMARKS.md) ----
if(MHG_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(mhg_motion_bench bench/motion_bench.cpp)
  target_link_libraries(mhg_motion_bench PRIVATE mhg::synth mhg::wire benchmark::benchmark)
  add_executable(mhg_cluster_bench bench/cluster_bench.cpp)
  target_link_libraries(mhg_cluster_bench PRIVATE mhg::cluster benchmark::benchmark)
  add_executable(mhg_splat_bench bench/splat_bench.cpp)
  target_link_libraries(mhg_splat_bench PRIVATE mhg::synth mhg::splat benchmark::benchmark)
  if(MHG_BUILD_SERVER)
    add_executable(mhg_torch_bench bench/torch_bench.cpp)
    target_link_libraries(mhg_torch_bench PRIVATE mhg::networks ${TORCH_LIBRARIES} benchmark::benchmark)
    target_precompile_headers(mhg_torch_bench PRIVATE <torch/torch.h>)
    add_executable(mhg_train_bench bench/train_bench.cpp)
    target_link_libraries(mhg_train_bench PRIVATE mhg::train CLI11::CLI11 ${TORCH_LIBRARIES})
    target_compile_definitions(mhg_train_bench PRIVATE MHG_DATA_DIR="${MHG_DATA_DIR}")
    target_precompile_headers(mhg_train_bench REUSE_FROM mhg_torch_bench)
    add_executable(mhg_deform_net_bench bench/deform_net_bench.cpp)
    target_link_libraries(mhg_deform_net_bench PRIVATE mhg::train CLI11::CLI11 ${TORCH_LIBRARIES})
    target_precompile_headers(mhg_deform_net_bench REUSE_FROM mhg_torch_bench)
  endif()
  if(MHG_BUILD_CLIENTS)
    add_executable(mhg_render_bench bench/render_bench.cpp)
    target_link_libraries(mhg_render_bench PRIVATE mhg::render mhg::synth CLI11::CLI11)
  endif()
  add_executable(mhg_journal_bench bench/journal_bench.cpp)
  target_link_libraries(mhg_journal_bench PRIVATE mhg::control CLI11::CLI11)
  add_executable(mhg_soak_bench bench/soak_bench.cpp)
  target_link_libraries(mhg_soak_bench PRIVATE mhg::net CLI11::CLI11 Threads::Threads)
  add_executable(mhg_net_bench bench/net_bench.cpp)
  target_link_libraries(mhg_net_bench PRIVATE mhg::net mhg::auth mhg::tls mhg::proto gRPC::grpc++ CLI11::CLI11 Threads::Threads)
endif()

# ---- the headless OpenXR runtime, through the real loader; Khronos' hello_xr on it ----
if(MHG_BUILD_CLIENTS)
  find_package(PkgConfig REQUIRED)
  find_package(Vulkan REQUIRED)
  pkg_check_modules(OPENXR REQUIRED IMPORTED_TARGET openxr)
  add_executable(mhg_xr_tests xr/script_test.cpp xr/runtime_api_test.cpp xr/renderer_seams_test.cpp)
  target_link_libraries(mhg_xr_tests PRIVATE mhg::xr_runtime mhg::render mhg::synth PkgConfig::OPENXR Vulkan::Vulkan
                        nlohmann_json::nlohmann_json
                        GTest::gtest_main ${CMAKE_DL_LIBS})
  target_compile_definitions(mhg_xr_tests PRIVATE MHG_XR_RUNTIME_JSON="${MHG_XR_RUNTIME_JSON}"
                             MHG_XR_EXAMPLE_SCRIPT="${PROJECT_SOURCE_DIR}/client_xr/runtime/examples/turn_and_squeeze.json"
                             MHG_XR_RUNTIME_LIB="$<TARGET_FILE:mhg_xr_runtime_module>")
  add_dependencies(mhg_xr_tests mhg_xr_runtime_module)
  gtest_discover_tests(mhg_xr_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS xr TIMEOUT 120)

  if(MHG_BUILD_BENCH)
    add_executable(mhg_xr_runtime_bench bench/xr_runtime_bench.cpp)
    target_link_libraries(mhg_xr_runtime_bench PRIVATE PkgConfig::OPENXR Vulkan::Vulkan CLI11::CLI11)
    target_compile_definitions(mhg_xr_runtime_bench PRIVATE MHG_XR_RUNTIME_JSON="${MHG_XR_RUNTIME_JSON}")
    add_dependencies(mhg_xr_runtime_bench mhg_xr_runtime_module)
  endif()

  # mhg-xr: its controls on their own, and the client on the headless runtime with a real server.
  if(TARGET mhg-server)
    add_executable(mhg_xr_client_tests xr/interaction_test.cpp xr/xr_client_test.cpp)
    target_link_libraries(mhg_xr_client_tests PRIVATE mhg_xr_client mhg::render mhg::imaging mhg::net mhg::auth
                          nlohmann_json::nlohmann_json GTest::gtest_main Threads::Threads)
    target_compile_definitions(mhg_xr_client_tests PRIVATE ${INTEGRATION_DEFS} MHG_XR_BIN="$<TARGET_FILE:mhg-xr>"
                               MHG_XR_RUNTIME_JSON="${MHG_XR_RUNTIME_JSON}")
    add_dependencies(mhg_xr_client_tests mhg-xr mhg-server mhg-ctl mhg_xr_runtime_module)
    gtest_discover_tests(mhg_xr_client_tests DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS xr RUN_SERIAL TRUE TIMEOUT 300 FIXTURES_REQUIRED test_cache)
  endif()

  # Clocks and frame rates: run alone, so the rest of the suite does not move them.
  find_program(HELLO_XR hello_xr REQUIRED)
  add_executable(mhg_xr_timing_tests xr/hello_xr_test.cpp xr/timing_test.cpp)
  target_link_libraries(mhg_xr_timing_tests PRIVATE mhg::imaging PkgConfig::OPENXR Vulkan::Vulkan
                        nlohmann_json::nlohmann_json GTest::gtest_main Threads::Threads)
  target_compile_definitions(mhg_xr_timing_tests PRIVATE MHG_XR_RUNTIME_JSON="${MHG_XR_RUNTIME_JSON}" MHG_HELLO_XR="${HELLO_XR}")
  if(MHG_SANITIZE)
    # A sanitized runtime loads into Debian's uninstrumented hello_xr only with ASan's runtime
    # preloaded (it must come first in the process).
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE ASAN_RUNTIME
                    OUTPUT_STRIP_TRAILING_WHITESPACE)
    target_compile_definitions(mhg_xr_timing_tests PRIVATE MHG_SANITIZER_PRELOAD="${ASAN_RUNTIME}")
  endif()
  add_dependencies(mhg_xr_timing_tests mhg_xr_runtime_module)
  gtest_discover_tests(mhg_xr_timing_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS xr TIMEOUT 180 RUN_SERIAL TRUE)
endif()

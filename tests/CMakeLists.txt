find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(mhg_unit_tests
  unit/so3_test.cpp
  unit/ply_test.cpp
  unit/motion_tree_test.cpp
  unit/composition_test.cpp
  unit/controls_test.cpp
  unit/synth_test.cpp
  unit/bundle_test.cpp
  unit/wire_test.cpp)
target_link_libraries(mhg_unit_tests PRIVATE mhg::synth mhg::bundle mhg::net GTest::gtest_main)
gtest_discover_tests(mhg_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

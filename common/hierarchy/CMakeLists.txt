mhg_library(hierarchy
  SOURCES src/motion_tree.cpp src/dot.cpp src/controls.cpp src/node_network.cpp src/packed_networks.cpp
          src/motion_engine.cpp src/motion_gap.cpp
  DEPS mhg::math)
# The kernel file simd_instances.inc compiles is found by name from the source folder.
target_include_directories(mhg_hierarchy PRIVATE src)
# No fused multiply-adds in the node networks' kernels: every output is the same sum in the same
# order on every instruction set, so a frame is bit-identical on every server of a deployment.
set_source_files_properties(src/packed_networks.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

find_package(nanoflann REQUIRED)
mhg_library(cluster
  SOURCES src/neighbours.cpp src/spanning_tree.cpp src/condensed_tree.cpp src/hdbscan.cpp src/matching.cpp
  PRIVATE_DEPS nanoflann::nanoflann)

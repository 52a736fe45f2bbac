mhg_library(cli SOURCES src/progress_bar.cpp)

mhg_library(net SOURCES src/wire.cpp DEPS mhg::hierarchy mhg::scene mhg::proto)

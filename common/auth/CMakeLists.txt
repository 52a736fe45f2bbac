mhg_library(auth SOURCES src/auth_file.cpp PRIVATE_DEPS mhg::tls)

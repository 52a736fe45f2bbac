mhg_library(tls SOURCES src/digest.cpp src/pem.cpp PRIVATE_DEPS OpenSSL::Crypto)

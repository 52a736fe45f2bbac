mhg_library(bundle SOURCES src/model_bundle.cpp DEPS mhg::hierarchy mhg::scene PRIVATE_DEPS nlohmann_json::nlohmann_json)

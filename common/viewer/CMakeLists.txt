# What the clients that draw share: the renderer kept in step with the session.
mhg_library(viewer SOURCES src/viewer.cpp DEPS mhg::render mhg::net PRIVATE_DEPS spdlog::spdlog)

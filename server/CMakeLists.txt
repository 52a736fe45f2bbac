# Everything the GPU server runs: node networks, serving, training. LibTorch is linked only here.
add_subdirectory(networks)
add_subdirectory(service)
add_subdirectory(train)

add_executable(mhg-server app/main.cpp)
target_link_libraries(mhg-server PRIVATE mhg::server_service mhg::networks mhg::synth CLI11::CLI11 spdlog::spdlog)

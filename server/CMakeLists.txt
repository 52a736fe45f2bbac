# mhg-server and (later) the offline pipeline. LibTorch is linked only here.
add_subdirectory(motion)
add_subdirectory(service)
add_subdirectory(train)

add_executable(mhg-server app/main.cpp)
target_link_libraries(mhg-server PRIVATE mhg::server_service mhg::synth CLI11::CLI11 spdlog::spdlog)

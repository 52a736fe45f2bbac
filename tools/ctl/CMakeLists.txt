add_executable(mhg-ctl main.cpp commands.cpp)
target_link_libraries(mhg-ctl PRIVATE mhg::net mhg::proto gRPC::grpc++ CLI11::CLI11 nlohmann_json::nlohmann_json)

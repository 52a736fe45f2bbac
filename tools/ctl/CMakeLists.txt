add_executable(mhg-ctl main.cpp reports.cpp)
target_link_libraries(mhg-ctl PRIVATE mhg::net mhg::wire mhg::proto gRPC::grpc++ CLI11::CLI11 nlohmann_json::nlohmann_json)

add_executable(mhg-render main.cpp)
target_link_libraries(mhg-render PRIVATE mhg::cli mhg::net mhg::wire mhg::splat mhg::proto gRPC::grpc++ CLI11::CLI11)

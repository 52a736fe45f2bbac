# The wire API, compiled once into mhg_proto (messages and gRPC stubs): ours, and gRPC's health
# service (a copy of grpc/health/v1/health.proto, which Debian does not ship) for the clients
# that probe a server (mhg-ctl health).
set(GEN ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${GEN})
find_program(GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)
set(GEN_FILES)
foreach(name mhg/v1/motion health)
  set(files ${GEN}/${name}.pb.cc ${GEN}/${name}.pb.h ${GEN}/${name}.grpc.pb.cc ${GEN}/${name}.grpc.pb.h)
  add_custom_command(
    OUTPUT ${files}
    COMMAND protobuf::protoc --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
            --cpp_out=${GEN} --grpc_out=${GEN} --plugin=protoc-gen-grpc=${GRPC_CPP_PLUGIN}
            ${CMAKE_CURRENT_SOURCE_DIR}/${name}.proto
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.proto
    COMMENT "Generating C++ from ${name}.proto")
  list(APPEND GEN_FILES ${files})
endforeach()
add_library(mhg_proto STATIC ${GEN_FILES})
add_library(mhg::proto ALIAS mhg_proto)
target_include_directories(mhg_proto PUBLIC ${GEN})
target_link_libraries(mhg_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)

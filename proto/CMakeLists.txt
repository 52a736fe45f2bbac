# The wire API, compiled once into mhg_proto (messages and gRPC stubs).
set(PROTO_SRC ${CMAKE_CURRENT_SOURCE_DIR}/mhg/v1/motion.proto)
set(GEN ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${GEN})
find_program(GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)
set(GEN_FILES ${GEN}/mhg/v1/motion.pb.cc ${GEN}/mhg/v1/motion.pb.h
              ${GEN}/mhg/v1/motion.grpc.pb.cc ${GEN}/mhg/v1/motion.grpc.pb.h)
add_custom_command(
  OUTPUT ${GEN_FILES}
  COMMAND protobuf::protoc --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
          --cpp_out=${GEN} --grpc_out=${GEN} --plugin=protoc-gen-grpc=${GRPC_CPP_PLUGIN} ${PROTO_SRC}
  DEPENDS ${PROTO_SRC}
  COMMENT "Generating C++ from motion.proto")
add_library(mhg_proto STATIC ${GEN_FILES})
add_library(mhg::proto ALIAS mhg_proto)
target_include_directories(mhg_proto PUBLIC ${GEN})
target_link_libraries(mhg_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)

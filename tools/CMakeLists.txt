add_subdirectory(ctl)
add_subdirectory(render)
add_subdirectory(synth)

# Python stubs for scripting (tools/python), generated with Debian's grpc_python_plugin.
find_program(GRPC_PYTHON_PLUGIN grpc_python_plugin)
find_program(MHG_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(GRPC_PYTHON_PLUGIN AND MHG_PYTHON)
  set(PY_OUT ${CMAKE_BINARY_DIR}/python)
  set(PY_STUBS ${PY_OUT}/mhg/v1/motion_pb2.py ${PY_OUT}/mhg/v1/motion_pb2_grpc.py)
  add_custom_command(
    OUTPUT ${PY_STUBS}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PY_OUT}/mhg/v1
    COMMAND protobuf::protoc --proto_path=${PROJECT_SOURCE_DIR}/proto --python_out=${PY_OUT} --grpc_out=${PY_OUT}
            --plugin=protoc-gen-grpc=${GRPC_PYTHON_PLUGIN} ${PROJECT_SOURCE_DIR}/proto/mhg/v1/motion.proto
    COMMAND ${CMAKE_COMMAND} -E touch ${PY_OUT}/mhg/__init__.py ${PY_OUT}/mhg/v1/__init__.py
    DEPENDS ${PROJECT_SOURCE_DIR}/proto/mhg/v1/motion.proto
    COMMENT "Generating Python stubs")
  add_custom_target(mhg_python_stubs ALL DEPENDS ${PY_STUBS})
endif()

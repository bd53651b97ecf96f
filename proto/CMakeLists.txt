# The versioned API schema, compiled to C++ for the client (and, later, the server).
find_package(Protobuf REQUIRED)
set(TASKSEQ_PROTO ${CMAKE_CURRENT_SOURCE_DIR}/taskseq/v1/planner.proto)
set(TASKSEQ_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/taskseq/v1)
add_custom_command(
  OUTPUT ${TASKSEQ_PROTO_OUT}/planner.pb.cc ${TASKSEQ_PROTO_OUT}/planner.pb.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${TASKSEQ_PROTO_OUT}
  COMMAND protobuf::protoc --cpp_out=${CMAKE_CURRENT_BINARY_DIR} -I ${CMAKE_CURRENT_SOURCE_DIR}
          ${TASKSEQ_PROTO}
  DEPENDS ${TASKSEQ_PROTO} protobuf::protoc
  COMMENT "protoc planner.proto")
add_library(taskseq_proto STATIC ${TASKSEQ_PROTO_OUT}/planner.pb.cc)
target_include_directories(taskseq_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(taskseq_proto PUBLIC protobuf::libprotobuf)
# Generated code is not ours to warn about.
target_compile_options(taskseq_proto PRIVATE -w)

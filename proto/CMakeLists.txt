# The versioned API schema, compiled to C++: messages for everyone, gRPC stubs for the
# service and its clients.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
set(TASKSEQ_PROTO_DIR ${CMAKE_CURRENT_SOURCE_DIR}/taskseq/v1)
set(TASKSEQ_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/taskseq/v1)
add_custom_command(
  OUTPUT ${TASKSEQ_PROTO_OUT}/planner.pb.cc ${TASKSEQ_PROTO_OUT}/planner.pb.h
         ${TASKSEQ_PROTO_OUT}/planner_service.pb.cc ${TASKSEQ_PROTO_OUT}/planner_service.pb.h
         ${TASKSEQ_PROTO_OUT}/planner_service.grpc.pb.cc
         ${TASKSEQ_PROTO_OUT}/planner_service.grpc.pb.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${TASKSEQ_PROTO_OUT}
  COMMAND protobuf::protoc --cpp_out=${CMAKE_CURRENT_BINARY_DIR} -I ${CMAKE_CURRENT_SOURCE_DIR}
          ${TASKSEQ_PROTO_DIR}/planner.proto ${TASKSEQ_PROTO_DIR}/planner_service.proto
  COMMAND protobuf::protoc --grpc_out=${CMAKE_CURRENT_BINARY_DIR}
          --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
          -I ${CMAKE_CURRENT_SOURCE_DIR} ${TASKSEQ_PROTO_DIR}/planner_service.proto
  DEPENDS ${TASKSEQ_PROTO_DIR}/planner.proto ${TASKSEQ_PROTO_DIR}/planner_service.proto
          protobuf::protoc gRPC::grpc_cpp_plugin
  COMMENT "protoc taskseq/v1")
add_library(taskseq_proto STATIC ${TASKSEQ_PROTO_OUT}/planner.pb.cc
                                 ${TASKSEQ_PROTO_OUT}/planner_service.pb.cc
                                 ${TASKSEQ_PROTO_OUT}/planner_service.grpc.pb.cc)
target_include_directories(taskseq_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(taskseq_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
# Generated code is not ours to warn about.
target_compile_options(taskseq_proto PRIVATE -w)

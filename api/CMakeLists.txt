find_package(gRPC CONFIG REQUIRED)

# What a client and the server share, with no service behind it: job files read, the
# workspace a job names, errors under the proto's field paths and as gRPC statuses.
add_library(taskseq_api STATIC job_files.cc workspace_spec.cc field_paths.cc status_mapping.cc)
target_include_directories(taskseq_api PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(taskseq_api PUBLIC taskseq_proto gRPC::grpc++ absl::status absl::statusor
                      PRIVATE taskseq_model taskseq_common absl::strings)

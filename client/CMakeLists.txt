find_package(gRPC CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)

# The API client: a Planner server's calls over any channel. It knows the API, not the service.
add_library(taskseq_client STATIC planner_client.cc)
target_include_directories(taskseq_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(taskseq_client PUBLIC taskseq_api taskseq_proto gRPC::grpc++)

# The service's code run in this process: the CLI's in-process planner, the loopback server
# tests and benchmarks use, and plots, which rebuild a job's cell here. The only part of the
# client that links the service.
add_library(taskseq_local STATIC local_planner.cc svg_plot.cc)
target_link_libraries(taskseq_local PUBLIC taskseq_client PRIVATE taskseq_service
                      absl::str_format)

add_executable(taskseq main.cc connection_flags.cc progress_bar.cc gtsp_command.cc
               model_command.cc solve_command.cc service_commands.cc)
target_link_libraries(taskseq PRIVATE taskseq_local taskseq_client taskseq_core CLI11::CLI11
                      nlohmann_json::nlohmann_json absl::str_format spdlog::spdlog)

find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Job files, results and plots: shared by the CLI and the benchmarks.
add_library(taskseq_client STATIC svg_plot.cc progress_bar.cc planner_client.cc local_planner.cc
            connection_flags.cc)
target_include_directories(taskseq_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(taskseq_client PUBLIC taskseq_service CLI11::CLI11
                      PRIVATE absl::str_format)

add_executable(taskseq main.cc gtsp_command.cc model_command.cc solve_command.cc
               service_commands.cc)
find_package(spdlog REQUIRED)
target_link_libraries(taskseq PRIVATE taskseq_client CLI11::CLI11 nlohmann_json::nlohmann_json
                      absl::str_format spdlog::spdlog)

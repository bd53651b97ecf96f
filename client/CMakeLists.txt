find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Job files, results and plots: shared by the CLI and the benchmarks.
add_library(taskseq_client STATIC job.cc svg_plot.cc progress_bar.cc)
target_include_directories(taskseq_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(taskseq_client PUBLIC taskseq_core taskseq_proto
                      PRIVATE nlohmann_json::nlohmann_json absl::str_format)

add_executable(taskseq main.cc gtsp_command.cc model_command.cc solve_command.cc)
target_link_libraries(taskseq PRIVATE taskseq_client CLI11::CLI11 nlohmann_json::nlohmann_json
                      absl::str_format)

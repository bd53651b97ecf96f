find_package(CLI11 CONFIG REQUIRED)
add_executable(taskseq main.cc)
target_link_libraries(taskseq PRIVATE taskseq_core CLI11::CLI11)

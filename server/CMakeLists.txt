find_package(gRPC CONFIG REQUIRED)
find_package(spdlog REQUIRED)
find_package(OpenSSL REQUIRED)

# The service: jobs (proto <-> core), caches, the Planner implementation. The server binary
# and the CLI's in-process mode both run it.
add_library(taskseq_service STATIC job.cc robot_loading.cc cell_assembly.cc
            field_conversion.cc content_hash.cc disk_cache.cc
            admission.cc bearer_token.cc model_cache.cc solve_progress.cc solve_session.cc
            planner_service.cc)
target_include_directories(taskseq_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(taskseq_service PUBLIC taskseq_core taskseq_api taskseq_proto gRPC::grpc++
                      PRIVATE absl::str_format spdlog::spdlog OpenSSL::Crypto)

find_package(CLI11 CONFIG REQUIRED)
add_executable(taskseq-server server_main.cc reflection_guard.cc)
target_link_libraries(taskseq-server PRIVATE taskseq_service CLI11::CLI11 gRPC::grpc++_reflection
                      spdlog::spdlog)

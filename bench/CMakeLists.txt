# Benchmarks land in build/bench/; each prints a table beside its baseline, as ratios.
find_package(CLI11 CONFIG REQUIRED)
function(taskseq_add_bench name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARGN} benchmark::benchmark CLI11::CLI11)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE TASKSEQ_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endfunction()

taskseq_add_bench(correlation_bench taskseq_sequencing)
taskseq_add_bench(gtsp_bench taskseq_gtsp)
taskseq_add_bench(point_tour_bench taskseq_geometry taskseq_gtsp)
target_compile_definitions(gtsp_bench PRIVATE TASKSEQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

find_package(nlohmann_json 3 REQUIRED)
find_package(ompl REQUIRED)
taskseq_add_bench(roadmap_bench taskseq_roadmap nlohmann_json::nlohmann_json ${OMPL_LIBRARIES})
target_include_directories(roadmap_bench PRIVATE ${OMPL_INCLUDE_DIRS})
target_compile_definitions(roadmap_bench PRIVATE TASKSEQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                 TASKSEQ_BINARY_DIR="${CMAKE_BINARY_DIR}")

taskseq_add_bench(collision_bench taskseq_model nlohmann_json::nlohmann_json)
target_compile_definitions(collision_bench PRIVATE TASKSEQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

taskseq_add_bench(planar_bench taskseq_service)
target_compile_definitions(planar_bench PRIVATE TASKSEQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

taskseq_add_bench(robot_bench taskseq_service)
target_compile_definitions(robot_bench PRIVATE TASKSEQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

find_package(spdlog REQUIRED)
taskseq_add_bench(service_bench taskseq_local taskseq_service spdlog::spdlog)
target_compile_definitions(service_bench PRIVATE TASKSEQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

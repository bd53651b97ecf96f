find_package(gRPC CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)

# The API client: a Planner server's calls over any channel. It knows the API, not the service.
add_library(taskseq_client STATIC planner_client.cc)
target_include_directories(taskseq_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(taskseq_client PUBLIC taskseq_api taskseq_proto gRPC::grpc++)

# The tour viewer's page and scripts, built into the binary: three.js and its OrbitControls
# from Debian's libjs-three, the page and the viewer from client/viewer/.
find_path(THREE_JS_DIR three.min.js PATHS /usr/share/javascript/three NO_DEFAULT_PATH REQUIRED)
set(viewer_assets)
foreach(asset "ThreeJs=${THREE_JS_DIR}/three.min.js"
              "OrbitControlsJs=${THREE_JS_DIR}/examples/js/controls/OrbitControls.js"
              "TourViewerHtml=${CMAKE_CURRENT_SOURCE_DIR}/viewer/tour_viewer.html"
              "TourViewerJs=${CMAKE_CURRENT_SOURCE_DIR}/viewer/tour_viewer.js")
  string(REPLACE "=" ";" parts "${asset}")
  list(GET parts 0 function)
  list(GET parts 1 input)
  set(output "${CMAKE_CURRENT_BINARY_DIR}/viewer_${function}.cc")
  add_custom_command(
    OUTPUT "${output}"
    COMMAND ${CMAKE_COMMAND} -DIN=${input} -DOUT=${output} -DFUNCTION=${function}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/viewer/embed_asset.cmake
    DEPENDS "${input}" ${CMAKE_CURRENT_SOURCE_DIR}/viewer/embed_asset.cmake
    COMMENT "Embedding ${input}" VERBATIM)
  list(APPEND viewer_assets "${output}")
endforeach()
# The scripts are longer than the 64 KiB a string literal must be allowed to reach; GCC and
# Clang take them whole.
set_source_files_properties(${viewer_assets} PROPERTIES COMPILE_OPTIONS -Wno-overlength-strings)

# The service's code run in this process: the CLI's in-process planner, the loopback server
# tests and benchmarks use, and plots, which rebuild a job's cell here. The only part of the
# client that links the service.
add_library(taskseq_local STATIC local_planner.cc svg_plot.cc tour_html.cc ${viewer_assets})
# Public: the plots take the job as the service's LoadJob builds it.
target_link_libraries(taskseq_local PUBLIC taskseq_client taskseq_service
                      PRIVATE absl::str_format nlohmann_json::nlohmann_json)

add_executable(taskseq main.cc connection_flags.cc progress_bar.cc gtsp_command.cc
               model_command.cc solve_command.cc service_commands.cc)
target_link_libraries(taskseq PRIVATE taskseq_local taskseq_client taskseq_core CLI11::CLI11
                      nlohmann_json::nlohmann_json absl::str_format spdlog::spdlog)

# One GoogleTest binary per module; each links only its own module, which proves the DAG.
taskseq_add_test(common_test
  SOURCES common/termination_test.cc common/random_test.cc common/point_index_test.cc
          common/memory_budget_test.cc common/parallel_for_test.cc common/stop_status_test.cc
          common/huge_pages_test.cc common/read_file_test.cc
  DEPS taskseq_common)

taskseq_add_test(geometry_test
  SOURCES geometry/pose_test.cc geometry/task_distance_test.cc geometry/point_tour_test.cc
  DEPS taskseq_geometry)

taskseq_add_test(kinematics_test
  SOURCES kinematics/joint_space_test.cc kinematics/torus_copies_test.cc
          kinematics/planar_arm_test.cc kinematics/analytic_ik_test.cc
          kinematics/serial_chain_test.cc
  DEPS taskseq_kinematics)

find_package(nlohmann_json 3 REQUIRED)
taskseq_add_test(sequencing_test
  SOURCES sequencing/correlation_test.cc sequencing/pipeline_test.cc sequencing/stages_test.cc
          sequencing/leg_cache_test.cc sequencing/torus_lift_test.cc
          sequencing/gtsp_windows_test.cc
  DEPS taskseq_sequencing nlohmann_json::nlohmann_json)

taskseq_add_test(gtsp_test
  SOURCES gtsp/gtsplib_io_test.cc gtsp/instance_test.cc gtsp/solver_test.cc
  DEPS taskseq_gtsp)

taskseq_add_test(collision_test
  SOURCES collision/convex_hull_test.cc collision/fcl_world_test.cc collision/planar_scene_test.cc
          collision/sphere_model_test.cc
  DEPS taskseq_collision nlohmann_json::nlohmann_json)

taskseq_add_test(roadmap_test
  SOURCES roadmap/roadmap_test.cc roadmap/edge_cost_oracle_test.cc
  DEPS taskseq_roadmap)

taskseq_add_test(server_test
  SOURCES server/job_test.cc server/robot_job_test.cc server/admission_test.cc
          server/disk_cache_test.cc server/bearer_token_test.cc server/solve_progress_test.cc
  DEPS taskseq_service GTest::gmock)

taskseq_add_test(api_test
  SOURCES api/status_mapping_test.cc
  DEPS taskseq_api)

# The service on a real loopback server, through our client.
taskseq_add_test(service_test
  SOURCES server/planner_service_test.cc
  DEPS taskseq_local taskseq_service GTest::gmock)

# The plots and the tour page, built in this process.
taskseq_add_test(client_test
  SOURCES client/tour_html_test.cc
  DEPS taskseq_local GTest::gmock nlohmann_json::nlohmann_json)

# The CLI itself: exit codes and one-line messages.
add_test(NAME cli.solve_reports_a_bad_job
         COMMAND taskseq solve ${PROJECT_SOURCE_DIR}/tests/client/data/bad_quaternion.json)
set_tests_properties(cli.solve_reports_a_bad_job PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.solve_bad_job_message
         COMMAND sh -c "$<TARGET_FILE:taskseq> solve ${PROJECT_SOURCE_DIR}/tests/client/data/bad_quaternion.json 2>&1; test $? -eq 2")
set_tests_properties(cli.solve_bad_job_message PROPERTIES
                     PASS_REGULAR_EXPRESSION "tasks\\[1\\]\\.pose\\.orientation: quaternion norm is 2")
add_test(NAME cli.gtsp_reports_a_malformed_file
         COMMAND sh -c "$<TARGET_FILE:taskseq> gtsp ${PROJECT_SOURCE_DIR}/tests/client/data/unknown_vertex.gtsp 2>&1; test $? -eq 2")
set_tests_properties(cli.gtsp_reports_a_malformed_file PROPERTIES
                     PASS_REGULAR_EXPRESSION "unknown_vertex.gtsp:12: set 2 names vertex 5")
add_test(NAME cli.gtsp_json COMMAND taskseq gtsp ${PROJECT_SOURCE_DIR}/examples/gtsp/11berlin52.gtsp --json)
set_tests_properties(cli.gtsp_json PROPERTIES PASS_REGULAR_EXPRESSION "\"cost\":4040")
add_test(NAME cli.gtsp_cold_trials
         COMMAND taskseq gtsp ${PROJECT_SOURCE_DIR}/examples/gtsp/11berlin52.gtsp --cold-trials 2 --json)
set_tests_properties(cli.gtsp_cold_trials PROPERTIES PASS_REGULAR_EXPRESSION "\"cost\":4040")
add_test(NAME cli.gtsp_refuses_too_many_cold_trials
         COMMAND sh -c "$<TARGET_FILE:taskseq> gtsp ${PROJECT_SOURCE_DIR}/examples/gtsp/11berlin52.gtsp --cold-trials 1001 2>&1; test $? -ne 0")
set_tests_properties(cli.gtsp_refuses_too_many_cold_trials PROPERTIES
                     PASS_REGULAR_EXPRESSION "--cold-trials: Value 1001 not in range 0 to 1000")
add_test(NAME cli.solve_planar COMMAND taskseq solve ${PROJECT_SOURCE_DIR}/examples/planar_rr_pi.json)
set_tests_properties(cli.solve_planar PROPERTIES PASS_REGULAR_EXPRESSION "21 of 30 tasks reached, 9 unreachable")
add_test(NAME cli.solve_planar_svg
         COMMAND sh -c "$<TARGET_FILE:taskseq> solve ${PROJECT_SOURCE_DIR}/examples/planar_rr_pi.json --svg ${CMAKE_BINARY_DIR}/planar_rr_pi.svg > /dev/null && cat ${CMAKE_BINARY_DIR}/planar_rr_pi.svg")
set_tests_properties(cli.solve_planar_svg PROPERTIES
                     PASS_REGULAR_EXPRESSION "cost [0-9.]+ rad, 21 tasks reached, 9 unreachable</text>")
# A robot job's plot: the tool path in a top and a side view, each with both obstacles'
# outlines (kr5_panel has a floor and a panel). It was a crash (exit 139) before it was refused.
add_test(NAME cli.solve_robot_svg
         COMMAND sh -c "$<TARGET_FILE:taskseq> solve ${PROJECT_SOURCE_DIR}/examples/kr5_panel.json --svg ${CMAKE_BINARY_DIR}/kr5_panel.svg > /dev/null 2>&1 && grep -c '<polygon' ${CMAKE_BINARY_DIR}/kr5_panel.svg && grep -o '[a-z]* view ([^<]*' ${CMAKE_BINARY_DIR}/kr5_panel.svg")
set_tests_properties(cli.solve_robot_svg PROPERTIES
                     PASS_REGULAR_EXPRESSION "^4\ntop view \\(x right, y up\\) \\[m\\]\nside view \\(x right, z up\\) \\[m\\]\n$")
# The tour viewer in headless Chromium: the UR5 and planar pages read back, played, paused and
# photographed (the screenshots stay in tour-viewer/ of the build folder).
find_program(TASKSEQ_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(TASKSEQ_CHROMIUM chromium)
add_test(NAME cli.tour_viewer_in_a_browser
         COMMAND ${TASKSEQ_DEBIAN_PYTHON} ${PROJECT_SOURCE_DIR}/tests/client/tour_viewer_test.py
                 --cli $<TARGET_FILE:taskseq> --chromium ${TASKSEQ_CHROMIUM}
                 --examples ${PROJECT_SOURCE_DIR}/examples --out-dir ${CMAKE_BINARY_DIR}/tour-viewer)
set_tests_properties(cli.tour_viewer_in_a_browser PROPERTIES TIMEOUT 300)

# An output that cannot be written is refused before the solve (no tour is printed).
add_test(NAME cli.solve_refuses_an_output_it_cannot_write
         COMMAND sh -c "$<TARGET_FILE:taskseq> solve ${PROJECT_SOURCE_DIR}/examples/planar_rr_pi.json --html /nonexistent-taskseq/tour.html 2>&1; test $? -eq 2")
set_tests_properties(cli.solve_refuses_an_output_it_cannot_write PROPERTIES
                     PASS_REGULAR_EXPRESSION "^taskseq solve: --html /nonexistent-taskseq/tour.html: no folder /nonexistent-taskseq\n$")
# The server's --cache-dir none is memory only, as the CLI's is: no folder named "none".
add_test(NAME server.cache_dir_none_is_memory
         COMMAND sh -c "cd ${CMAKE_BINARY_DIR} && rm -rf cache-none-test && mkdir cache-none-test && cd cache-none-test && timeout 3 $<TARGET_FILE:taskseq-server> --listen 127.0.0.1:0 --cache-dir none 2>&1 | grep -o 'cache [a-z]*,'; test ! -e none && echo 'no folder none'")
set_tests_properties(server.cache_dir_none_is_memory PROPERTIES
                     PASS_REGULAR_EXPRESSION "^cache memory,\nno folder none\n$")

taskseq_add_test(model_test
  SOURCES model/urdf_model_test.cc model/moveit_scene_test.cc model/motionbenchmaker_test.cc
          model/xml_nesting_test.cc model/collada_check_test.cc
  DEPS taskseq_model GTest::gmock)
add_test(NAME cli.model_ur5
         COMMAND taskseq model ${PROJECT_SOURCE_DIR}/examples/robots/ur5/ur5.urdf --base base_link)
set_tests_properties(cli.model_ur5 PROPERTIES PASS_REGULAR_EXPRESSION "IK: UR closed form")
add_test(NAME cli.model_reports_a_bad_tip
         COMMAND sh -c "$<TARGET_FILE:taskseq> model ${PROJECT_SOURCE_DIR}/examples/robots/kr5/kr5.urdf --tip flange 2>&1; test $? -eq 2")
set_tests_properties(cli.model_reports_a_bad_tip PROPERTIES
                     PASS_REGULAR_EXPRESSION "tip_link: 'flange' is not a link")
add_test(NAME cli.solve_kr5 COMMAND taskseq solve ${PROJECT_SOURCE_DIR}/examples/kr5_panel.json)
set_tests_properties(cli.solve_kr5 PROPERTIES PASS_REGULAR_EXPRESSION "42 of 42 tasks reached")

# An independent client: Python's grpcio (Debian's), stubs generated from our proto at test
# time, against the real server binary.
add_test(NAME service.python_client
         COMMAND ${TASKSEQ_DEBIAN_PYTHON} ${PROJECT_SOURCE_DIR}/tests/server/python_client_test.py
                 --server $<TARGET_FILE:taskseq-server> --proto ${PROJECT_SOURCE_DIR}/proto
                 --examples ${PROJECT_SOURCE_DIR}/examples)
set_tests_properties(service.python_client PROPERTIES TIMEOUT 300)

add_test(NAME cli.against_a_server
         COMMAND sh ${PROJECT_SOURCE_DIR}/tests/server/cli_remote_test.sh $<TARGET_FILE:taskseq>
                 $<TARGET_FILE:taskseq-server> ${PROJECT_SOURCE_DIR}/examples)
add_test(NAME cli.health_in_process COMMAND taskseq health --cache-dir none)
set_tests_properties(cli.health_in_process PROPERTIES PASS_REGULAR_EXPRESSION "^SERVING")
# The CLI's in-process cache lives in the build tree during tests, not in $HOME.
set_tests_properties(cli.solve_planar cli.solve_planar_svg cli.solve_robot_svg
                     cli.solve_kr5 cli.solve_reports_a_bad_job cli.solve_bad_job_message PROPERTIES
                     ENVIRONMENT "XDG_CACHE_HOME=${CMAKE_BINARY_DIR}/test-cache")

# Deployment, as far as it can be tested without a container engine.
add_test(NAME deploy.manifests_and_entrypoint
         COMMAND ${TASKSEQ_DEBIAN_PYTHON} ${PROJECT_SOURCE_DIR}/tests/deploy/deploy_test.py
                 --deploy ${PROJECT_SOURCE_DIR}/deploy --server $<TARGET_FILE:taskseq-server>
                 --cli $<TARGET_FILE:taskseq>)

# Hostile input through the CLI, in process and against the server; malformed protobuf.
add_test(NAME service.hostile_input
         COMMAND ${TASKSEQ_DEBIAN_PYTHON} ${PROJECT_SOURCE_DIR}/tests/server/hostile_input_test.py
                 --cli $<TARGET_FILE:taskseq> --server $<TARGET_FILE:taskseq-server>
                 --examples ${PROJECT_SOURCE_DIR}/examples)
set_tests_properties(service.hostile_input PROPERTIES TIMEOUT 900)

# Soak: 200 solves, 8 clients, random cancellations, a kill -9 and a restart midway.
add_test(NAME service.wedge
         COMMAND ${TASKSEQ_DEBIAN_PYTHON} ${PROJECT_SOURCE_DIR}/tests/server/wedge_test.py
                 --server $<TARGET_FILE:taskseq-server> --proto ${PROJECT_SOURCE_DIR}/proto
                 --examples ${PROJECT_SOURCE_DIR}/examples)
set_tests_properties(service.wedge PROPERTIES TIMEOUT 600)

add_test(NAME service.soak
         COMMAND ${TASKSEQ_DEBIAN_PYTHON} ${PROJECT_SOURCE_DIR}/tests/server/soak_test.py
                 --server $<TARGET_FILE:taskseq-server> --proto ${PROJECT_SOURCE_DIR}/proto
                 --examples ${PROJECT_SOURCE_DIR}/examples)
set_tests_properties(service.soak PROPERTIES TIMEOUT 1200)

# Per-job memory and time bounds, under an address-space limit (not with sanitizers, whose
# shadow memory no such limit holds), with a control run that shows the limit would kill.
set(TASKSEQ_RLIMIT_FLAG "")
if(TASKSEQ_SANITIZE)
  set(TASKSEQ_RLIMIT_FLAG "--no-rlimit")
endif()
add_test(NAME service.resource_bounds
         COMMAND ${TASKSEQ_DEBIAN_PYTHON} ${PROJECT_SOURCE_DIR}/tests/server/resource_bounds_test.py
                 --server $<TARGET_FILE:taskseq-server> --proto ${PROJECT_SOURCE_DIR}/proto
                 --examples ${PROJECT_SOURCE_DIR}/examples ${TASKSEQ_RLIMIT_FLAG})
set_tests_properties(service.resource_bounds PROPERTIES TIMEOUT 600)

taskseq_add_test(refine_test
  SOURCES refine/fresh_plan_test.cc refine/leg_refiner_test.cc refine/path_validation_test.cc
          refine/stomp_test.cc
  DEPS taskseq_refine)

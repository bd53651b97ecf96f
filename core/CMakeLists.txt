# One static library per module (the DAG: common <- geometry <- kinematics <- collision <-
# {model, roadmap <- refine} <- sequencing;
# gtsp uses common only), gathered into taskseq_core, the one library server and client link.
taskseq_add_module(common
  SOURCES common/termination.cc common/point_index.cc common/memory_budget.cc
          common/stop_status.cc common/parallel_for.cc common/huge_pages.cc common/read_file.cc
  DEPS absl::status absl::statusor absl::strings Eigen3::Eigen Threads::Threads)

taskseq_add_module(geometry
  SOURCES geometry/pose.cc geometry/task_distance.cc geometry/point_tour.cc
  DEPS taskseq_common)

taskseq_add_module(kinematics
  SOURCES kinematics/joint_space.cc kinematics/torus_copies.cc kinematics/planar_arm.cc
          kinematics/serial_chain.cc kinematics/axis_geometry.cc
          kinematics/opw_arm.cc kinematics/ur_arm.cc kinematics/numeric_ik.cc kinematics/ik_solver.cc
  DEPS taskseq_geometry)

find_package(fcl REQUIRED)
find_package(Qhull CONFIG REQUIRED)
taskseq_add_module(collision
  SOURCES collision/motion_checker.cc collision/sphere_model.cc collision/convex_hull.cc
          collision/fcl_world.cc collision/planar_scene.cc
  DEPS taskseq_kinematics
  PRIVATE_DEPS fcl Qhull::qhull_r)

# Robot models from files: URDF (urdfdom), meshes (assimp), SRDF (TinyXML), MoveIt YAML.
find_package(urdfdom REQUIRED)
find_package(console_bridge REQUIRED)
find_package(assimp REQUIRED)
find_package(yaml-cpp REQUIRED)
taskseq_add_module(model
  SOURCES model/mesh_source.cc model/mesh_loader.cc model/srdf.cc model/urdf_model.cc
          model/moveit_scene.cc model/xml_nesting.cc model/collada_check.cc
  DEPS taskseq_collision
  PRIVATE_DEPS urdfdom::urdfdom_model console_bridge::console_bridge assimp::assimp yaml-cpp
               tinyxml absl::flat_hash_map)

taskseq_add_module(roadmap
  SOURCES roadmap/poisson_disk.cc roadmap/roadmap.cc roadmap/edge_costs.cc roadmap/edge_cost_oracle.cc
  DEPS taskseq_collision)

find_package(ompl REQUIRED)
taskseq_add_module(refine
  SOURCES refine/path_validation.cc refine/shortcut.cc refine/stomp.cc refine/fresh_plan.cc
          refine/leg_refiner.cc
  DEPS taskseq_collision
  PRIVATE_DEPS ${OMPL_LIBRARIES})
target_include_directories(taskseq_refine PRIVATE ${OMPL_INCLUDE_DIRS})

taskseq_add_module(gtsp
  SOURCES gtsp/instance.cc gtsp/symmetric_instance.cc gtsp/exact_solver.cc gtsp/solver.cc
          gtsp/gtsplib_io.cc
  DEPS taskseq_common)

taskseq_add_module(sequencing
  SOURCES sequencing/correlation.cc sequencing/planar_cell.cc sequencing/chain_cell.cc
          sequencing/leg_cache.cc sequencing/solve_state.cc sequencing/configurations.cc
          sequencing/edge_cost_stages.cc sequencing/task_space_tour.cc sequencing/gtsp_stage.cc
          sequencing/gtsp_windows.cc sequencing/refinement_stages.cc sequencing/take_result.cc sequencing/robotsp.cc
          sequencing/torus_lift.cc sequencing/pipeline.cc
  DEPS taskseq_roadmap taskseq_refine taskseq_gtsp)

add_library(taskseq_core STATIC taskseq_core.cc)
target_link_libraries(taskseq_core PUBLIC taskseq_sequencing taskseq_model)

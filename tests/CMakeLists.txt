# One GoogleTest binary per module; each links only its own module, which proves the DAG.
taskseq_add_test(common_test
  SOURCES common/termination_test.cc common/random_test.cc common/point_index_test.cc
  DEPS taskseq_common)

taskseq_add_test(geometry_test
  SOURCES geometry/pose_test.cc geometry/task_distance_test.cc
  DEPS taskseq_geometry)

taskseq_add_test(kinematics_test
  SOURCES kinematics/joint_space_test.cc kinematics/torus_copies_test.cc
          kinematics/planar_arm_test.cc
  DEPS taskseq_kinematics)

find_package(nlohmann_json 3 REQUIRED)
taskseq_add_test(sequencing_test
  SOURCES sequencing/correlation_test.cc sequencing/pipeline_test.cc
  DEPS taskseq_sequencing nlohmann_json::nlohmann_json)

taskseq_add_test(gtsp_test
  SOURCES gtsp/gtsplib_io_test.cc gtsp/solver_test.cc
  DEPS taskseq_gtsp)

taskseq_add_test(collision_test
  SOURCES collision/fcl_world_test.cc collision/planar_scene_test.cc
  DEPS taskseq_collision nlohmann_json::nlohmann_json)

taskseq_add_test(roadmap_test
  SOURCES roadmap/rgg_test.cc
  DEPS taskseq_roadmap)

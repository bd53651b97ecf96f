# One static library per module (the DAG: common <- geometry <- kinematics <- sequencing;
# gtsp uses common only), gathered into taskseq_core, the one library server and client link.
taskseq_add_module(common
  SOURCES common/termination.cc common/point_index.cc
  DEPS absl::status absl::statusor absl::strings Eigen3::Eigen Threads::Threads)

taskseq_add_module(geometry
  SOURCES geometry/pose.cc geometry/task_distance.cc
  DEPS taskseq_common)

taskseq_add_module(kinematics
  SOURCES kinematics/joint_space.cc kinematics/torus_copies.cc kinematics/planar_arm.cc
  DEPS taskseq_geometry)


taskseq_add_module(sequencing
  SOURCES sequencing/correlation.cc
  DEPS taskseq_kinematics)

add_library(taskseq_core STATIC taskseq_core.cc)
target_link_libraries(taskseq_core PUBLIC taskseq_sequencing)

# taskseq_add_module(NAME SOURCES ... [DEPS ...] [PRIVATE_DEPS ...])
# One static library per core module, so the linker enforces the module DAG:
# a module that reaches past its declared deps fails to link its own tests.
function(taskseq_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(taskseq_${name} STATIC ${ARG_SOURCES})
  target_include_directories(taskseq_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(taskseq_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

# taskseq_add_test(NAME SOURCES ... DEPS ...): one GoogleTest binary per module.
function(taskseq_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    TASKSEQ_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    TASKSEQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

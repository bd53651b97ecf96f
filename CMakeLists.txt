cmake_minimum_required(VERSION 3.22)
project(taskseq VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TASKSEQ_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TASKSEQ_TSAN "Build with ThreadSanitizer" OFF)
option(TASKSEQ_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; with ASan and UBSan)" OFF)
option(TASKSEQ_BUILD_TESTS "Build the unit tests" ON)
option(TASKSEQ_BUILD_BENCH "Build the benchmarks" ON)

if(TASKSEQ_SANITIZE OR TASKSEQ_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(TASKSEQ_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(TASKSEQ_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TASKSEQ_FUZZ needs clang (libFuzzer): configure with the fuzz preset")
  endif()
  # Coverage for the fuzzer in every library; only the targets link its main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)

# Executables land at build/taskseq and build/taskseq-server.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

find_package(absl CONFIG REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

include(cmake/taskseq_module.cmake)

add_subdirectory(core)
add_subdirectory(proto)
add_subdirectory(api)
add_subdirectory(server)
add_subdirectory(client)

if(TASKSEQ_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(TASKSEQ_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(TASKSEQ_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

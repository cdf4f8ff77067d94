cmake_minimum_required(VERSION 3.20)
project(dmoe VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(DMOE_WERROR "Treat warnings as errors" OFF)
option(DMOE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(DMOE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DMOE_BUILD_BENCH "Build the benchmarks in bench/" ON)
# The libFuzzer targets in fuzz/ (clang only; scripts/fuzz.sh): a build of the
# torch-free parser libraries alone, each with -fsanitize=fuzzer,address,undefined.
option(DMOE_FUZZ "Build only the torch-free libraries and the libFuzzer targets (clang)" OFF)

include(cmake/Warnings.cmake)
include(cmake/Dependencies.cmake)

enable_testing()

if(DMOE_FUZZ)
  add_subdirectory(core)
  add_subdirectory(dataset)
  add_subdirectory(labels)
  add_subdirectory(image)
  add_subdirectory(eval)
  add_subdirectory(shards)
  add_subdirectory(fuzz)
  return()
endif()

# Libraries, in data-flow order: each folder is one library with a public
# header directory (include/dmoe/<module>/) and the code of its CLI subcommand.
add_subdirectory(core)
add_subdirectory(dataset)
add_subdirectory(labels)
add_subdirectory(image)
add_subdirectory(synth)
add_subdirectory(rules)
add_subdirectory(annotate)
add_subdirectory(eval)
add_subdirectory(audit)
add_subdirectory(shards)
add_subdirectory(train)
add_subdirectory(eval/model)  # dmoe_eval_model: on top of the trainer's libraries
add_subdirectory(app)

if(DMOE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(DMOE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

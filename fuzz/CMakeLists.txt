# libFuzzer targets (fuzz/README.md, scripts/fuzz.sh): configured only with
# -DDMOE_FUZZ=ON and clang (the top-level CMakeLists then builds the torch-free
# libraries alone, every one instrumented: cmake/Warnings.cmake).

# The recipe and safetensors readers are torch-free, but their libraries
# (dmoe_train, dmoe_model) link LibTorch: their two sources are built here
# against the same public headers.
add_library(dmoe_fuzz_train STATIC ${PROJECT_SOURCE_DIR}/train/src/recipe.cpp
                                   ${PROJECT_SOURCE_DIR}/train/model/src/safetensors.cpp)
target_include_directories(dmoe_fuzz_train PUBLIC ${PROJECT_SOURCE_DIR}/train/include
                                                  ${PROJECT_SOURCE_DIR}/train/model/include)
target_link_libraries(dmoe_fuzz_train PUBLIC dmoe_core)

# Seeds: fuzz/corpus/<name>/ (fuzz/make_corpus.sh writes them).
set(DMOE_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set(DMOE_FUZZ_TARGETS "" CACHE INTERNAL "")

# dmoe_add_fuzzer(NAME LIBS...): fuzz_NAME from targets/NAME.cpp, and the CTest
# smoke test fuzz.NAME.seeds that runs it once over its seed corpus.
function(dmoe_add_fuzzer name)
  add_executable(fuzz_${name} targets/${name}.cpp)
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_test(NAME fuzz.${name}.seeds
           COMMAND fuzz_${name} -runs=0 -timeout=10 -rss_limit_mb=2048 -detect_leaks=1
                   ${DMOE_FUZZ_CORPUS}/${name})
  set_tests_properties(fuzz.${name}.seeds PROPERTIES
    LABELS fuzz
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
  set(DMOE_FUZZ_TARGETS "${DMOE_FUZZ_TARGETS};${name}" CACHE INTERNAL "")
endfunction()

dmoe_add_fuzzer(json dmoe_core)
dmoe_add_fuzzer(yaml dmoe_core)
dmoe_add_fuzzer(recipe dmoe_fuzz_train)
dmoe_add_fuzzer(safetensors dmoe_fuzz_train)
dmoe_add_fuzzer(npy dmoe_dataset)
dmoe_add_fuzzer(pickle dmoe_dataset)
dmoe_add_fuzzer(zip dmoe_dataset)
dmoe_add_fuzzer(hd_map dmoe_dataset)
dmoe_add_fuzzer(route_xml dmoe_dataset)
dmoe_add_fuzzer(anno_frame dmoe_dataset)
dmoe_add_fuzzer(result_file dmoe_eval)
dmoe_add_fuzzer(labels dmoe_labels)
dmoe_add_fuzzer(tar dmoe_shards)

# The list of targets, for scripts/fuzz.sh.
string(REPLACE ";" "\n" _targets "${DMOE_FUZZ_TARGETS}")
string(STRIP "${_targets}" _targets)
file(WRITE ${CMAKE_BINARY_DIR}/fuzz_targets.txt "${_targets}\n")

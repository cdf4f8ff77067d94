# Tests mirror the source folders: tests/<module>/*_test.cpp -> one gtest binary per module.
set(DMOE_TEST_DEFS
  DMOE_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
  DMOE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  DMOE_PYTHON="/usr/bin/python3"
  DMOE_BINARY="$<TARGET_FILE:dmoe>")

function(dmoe_add_test_dir name)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*_test.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(dmoe_${name}_tests ${srcs} ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp)
  target_include_directories(dmoe_${name}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_link_libraries(dmoe_${name}_tests PRIVATE ${ARGN} GTest::gtest_main GTest::gmock)
  target_compile_definitions(dmoe_${name}_tests PRIVATE ${DMOE_TEST_DEFS})
  add_dependencies(dmoe_${name}_tests dmoe)
  gtest_discover_tests(dmoe_${name}_tests DISCOVERY_TIMEOUT 60
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

dmoe_add_test_dir(core dmoe_core)
dmoe_add_test_dir(app dmoe_core)
dmoe_add_test_dir(dataset dmoe_dataset dmoe_core)
# Python repr() of decoded pickles, for comparing with python3 (test-only).
target_sources(dmoe_dataset_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support/pickle_repr.cpp)
dmoe_add_test_dir(labels dmoe_labels dmoe_dataset dmoe_core)
dmoe_add_test_dir(image dmoe_image dmoe_core)
dmoe_add_test_dir(synth dmoe_synth dmoe_image dmoe_dataset dmoe_core)
dmoe_add_test_dir(eval dmoe_eval dmoe_dataset dmoe_core)
dmoe_add_test_dir(closed_loop dmoe_closed_loop dmoe_synth dmoe_eval dmoe_dataset dmoe_core)
dmoe_add_test_dir(rules dmoe_rules dmoe_dataset dmoe_core)
dmoe_add_test_dir(annotate dmoe_annotate dmoe_rules dmoe_dataset dmoe_core)
# The annotate tests also cover its internal work scheduler (annotate/src).
target_include_directories(dmoe_annotate_tests PRIVATE ${CMAKE_SOURCE_DIR}/annotate/src)
dmoe_add_test_dir(shards dmoe_shards dmoe_dataset dmoe_core)
dmoe_add_test_dir(loader dmoe_loader dmoe_shards dmoe_dataset dmoe_core)
dmoe_add_test_dir(model dmoe_model dmoe_core)
dmoe_add_test_dir(train dmoe_train dmoe_model dmoe_loader dmoe_core)
dmoe_add_test_dir(eval_model dmoe_eval_model dmoe_train dmoe_model dmoe_loader dmoe_shards dmoe_dataset dmoe_core)
dmoe_add_test_dir(audit dmoe_audit dmoe_annotate dmoe_rules dmoe_image dmoe_dataset dmoe_core assimp::assimp)

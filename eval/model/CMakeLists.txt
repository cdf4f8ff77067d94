# dmoe_eval_model: open-loop evaluation of trained checkpoints (`dmoe
# eval-open-loop`) and the Planner for closed-loop agents. LibTorch; the
# metric parts (collision, classification) and the report are torch-free.
file(GLOB DMOE_EVAL_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dmoe_eval_model STATIC ${DMOE_EVAL_MODEL_SOURCES})
target_include_directories(dmoe_eval_model PUBLIC include PRIVATE src)
target_link_libraries(dmoe_eval_model PUBLIC dmoe_model dmoe_loader dmoe_core
                      PRIVATE dmoe_train dmoe_shards dmoe_image dmoe_dataset)

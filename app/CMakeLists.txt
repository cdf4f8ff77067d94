add_executable(dmoe main.cpp)
target_link_libraries(dmoe PRIVATE dmoe_core dmoe_dataset dmoe_eval dmoe_annotate)

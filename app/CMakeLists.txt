# The allocator setting (jemalloc + huge pages) as an object library, so that
# the benchmarks run with it too.
add_library(dmoe_allocator OBJECT allocator.cpp)
target_link_libraries(dmoe_allocator PUBLIC PkgConfig::JEMALLOC)
# The trainer's: the same, keeping freed pages (allocator.cpp).
add_library(dmoe_allocator_train OBJECT allocator.cpp)
target_compile_definitions(dmoe_allocator_train PRIVATE DMOE_ALLOCATOR_KEEP_PAGES)
target_link_libraries(dmoe_allocator_train PUBLIC PkgConfig::JEMALLOC)

# Git-style dispatch (dispatch.h): `dmoe NAME ...` runs dmoe-NAME from the same folder.
add_library(dmoe_dispatch STATIC dispatch.cpp)
target_link_libraries(dmoe_dispatch PUBLIC dmoe_core)

# `dmoe` itself links nothing that loads OpenCV or LibTorch (a lean start:
# scripts/bench/startup.sh).
add_executable(dmoe main.cpp)
target_link_libraries(dmoe PRIVATE dmoe_allocator dmoe_dispatch dmoe_annotate dmoe_eval dmoe_dataset dmoe_core)

# One executable dmoe-NAME per subcommand that needs OpenCV; building `dmoe` builds them.
set(DMOE_EXTERNAL_SUBCOMMANDS "")
# An optional fifth argument names another allocator object library.
function(dmoe_add_subcommand name library header registrar)
  set(allocator dmoe_allocator)
  if(ARGN)
    list(GET ARGN 0 allocator)
  endif()
  add_executable(dmoe-${name} subcommand_main.cpp)
  target_compile_definitions(dmoe-${name} PRIVATE DMOE_SUBCOMMAND="${name}" DMOE_SUBCOMMAND_HEADER="${header}"
                                                   DMOE_SUBCOMMAND_REGISTRAR=${registrar})
  target_link_libraries(dmoe-${name} PRIVATE ${allocator} dmoe_dispatch ${library} dmoe_core)
  add_dependencies(dmoe dmoe-${name})
  set(DMOE_EXTERNAL_SUBCOMMANDS "${DMOE_EXTERNAL_SUBCOMMANDS}\"${name}\"," PARENT_SCOPE)
endfunction()
dmoe_add_subcommand(synth dmoe_synth dmoe/synth/cli.h dmoe::synth::register_cli)
dmoe_add_subcommand(dataset dmoe_shards dmoe/shards/cli.h dmoe::shards::register_cli)
dmoe_add_subcommand(audit dmoe_audit dmoe/audit/cli.h dmoe::audit::register_cli)
dmoe_add_subcommand(eval-closed-loop dmoe_closed_loop dmoe/closed_loop/cli.h dmoe::closed_loop::register_cli)
# The trainer: LibTorch is loaded by dmoe-train only.
dmoe_add_subcommand(train dmoe_train dmoe/train/cli.h dmoe::train::register_cli dmoe_allocator_train)
target_compile_definitions(dmoe-train PRIVATE DMOE_SUBCOMMAND_PASSIVE_OPENMP)
# Open-loop evaluation of checkpoints: LibTorch too.
dmoe_add_subcommand(eval-open-loop dmoe_eval_model dmoe/eval_model/cli.h dmoe::eval_model::register_cli)
target_compile_definitions(dmoe-eval-open-loop PRIVATE DMOE_SUBCOMMAND_PASSIVE_OPENMP)
target_compile_definitions(dmoe PRIVATE DMOE_EXTERNAL_SUBCOMMANDS=${DMOE_EXTERNAL_SUBCOMMANDS})

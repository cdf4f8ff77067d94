// The main of an executable dmoe-NAME (app/CMakeLists.txt builds one per
// subcommand that needs OpenCV): `dmoe NAME ARGS...` execs it (dispatch.h).
#include DMOE_SUBCOMMAND_HEADER
#include "dispatch.h"

int main(int argc, char** argv) {
#ifdef DMOE_SUBCOMMAND_PASSIVE_OPENMP
  dmoe::app::ensure_passive_openmp(argv);
#endif
  return dmoe::app::run_as_subcommand(DMOE_SUBCOMMAND, argc, argv, DMOE_SUBCOMMAND_REGISTRAR);
}

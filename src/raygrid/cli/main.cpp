// The raygrid command: render and info here; view, bench and launches of several ranks in
// raygrid-full, the same commands with the viewer, Embree and MPI linked (full_program.h).
#include "raygrid/cli/commands.h"
#include "raygrid/cli/full_program.h"

int main(int argc, char** argv) {
  if (raygrid::needsFullProgram(argc, argv)) return raygrid::execFullProgram(argv);
  return raygrid::runCli(argc, argv);
}

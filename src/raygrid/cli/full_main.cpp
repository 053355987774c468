// raygrid-full: every subcommand with the viewer, Embree and MPI linked; the raygrid command
// runs it for view, bench and launches of several ranks.
#include "raygrid/cli/commands.h"

int main(int argc, char** argv) { return raygrid::runCli(argc, argv); }

// The lean raygrid executable hands the command lines that need the viewer, Embree or MPI to
// raygrid-full beside it, so that render, info, --version and --help load none of them.
#pragma once

namespace raygrid {

// Whether this command line runs in the full program: 'view' or 'bench' as the subcommand, or any
// command of a launch of several ranks (launchedRankCount() above 1).
bool needsFullProgram(int argc, char** argv);

// Replaces this process with the full program beside this executable, with the same arguments
// and environment (an MPI launcher's variables included). Returns only when that failed, after
// saying so on stderr: the exit status, 1.
int execFullProgram(char** argv);

}  // namespace raygrid

// Entry point of the raygrid command line; subcommands parse options and call the library.
// Returns the process exit status; never throws.
#pragma once

namespace raygrid {

int runCli(int argc, char** argv);

}  // namespace raygrid

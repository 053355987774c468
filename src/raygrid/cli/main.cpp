// The raygrid command: render, view, bench, info. All work happens in the library.
#include "raygrid/cli/commands.h"

int main(int argc, char** argv) { return raygrid::runCli(argc, argv); }

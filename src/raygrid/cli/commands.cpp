#include "raygrid/cli/commands.h"

namespace raygrid {
int runCli(int, char**) { return 0; }
}  // namespace raygrid

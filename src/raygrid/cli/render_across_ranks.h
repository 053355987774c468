// 'raygrid render' under mpirun or srun: every rank loads the scene and builds its world, rank 0
// owns the frame (progress, statistics, the image file) and every rank renders tiles of it.
#pragma once

#include "raygrid/cli/render_options.h"
#include "raygrid/distributed/launch_environment.h"

namespace raygrid {

// The exit status: 0, 1 for an error (printed once), 130 when rank 0 was interrupted (SIGINT)
// and wrote the partial image.
int renderAcrossRanks(const RenderOptions& opt, int launchedRanks);

}  // namespace raygrid

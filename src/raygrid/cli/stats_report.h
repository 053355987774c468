// The --stats report: times, rays by kind, throughput, grid and memory, printed for people.
// Numbers come from the renderer's and the grid's own counters; nothing is estimated.
#pragma once

#include <cstdio>

#include "raygrid/accel/world.h"
#include "raygrid/render/renderer.h"
#include "raygrid/scene/scene_desc.h"

namespace raygrid {

struct StatsTimes {
  double parseSeconds = 0, buildSeconds = 0, renderSeconds = 0;
};

void printStats(std::FILE* out, const SceneDesc& desc, const World& world, const Renderer& renderer,
                const StatsTimes& times);
// The same for counters gathered elsewhere (every rank's of a distributed render, summed).
void printStats(std::FILE* out, const SceneDesc& desc, const World& world, const RenderStats& s,
                const RenderSettings& rs, const StatsTimes& times);

}  // namespace raygrid

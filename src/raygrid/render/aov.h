// The render's outputs besides the shaded colour (AOVs): per pixel, what its centre's eye ray met
// (depth, normal, albedo, primitive) or what the grid did for it (cells visited, primitives tested).
#pragma once

#include <optional>
#include <span>
#include <string_view>

#include "raygrid/accel/world.h"
#include "raygrid/render/render_settings.h"
#include "raygrid/render/render_stats.h"

namespace raygrid {

// Every AOV's name as --aov spells it, colour first, in the order of the Aov enum.
std::span<const std::string_view> aovNames();
std::string_view aovName(Aov aov);
std::optional<Aov> parseAov(std::string_view name);

// An AOV other than colour traces one ray per pixel, through its centre, and shades nothing.
constexpr bool isSingleRayAov(Aov aov) { return aov != Aov::Color; }
// Cells and tests: counts, which 8-bit outputs show through a colour map.
constexpr bool isCountAov(Aov aov) { return aov == Aov::Cells || aov == Aov::Tests; }

// The pixel's value for the eye ray `ray`, which it traces once (counted in `stats`):
// - depth: the distance to the first hit, +inf for a miss;
// - cells, tests: what World::intersect did for this ray alone, exactly the counters --stats
//   sums (TraversalStats): cells the walk stepped through or leapt from, top and nested cells
//   alike, and triangle, sphere, outlier and plane tests, a leaf's padding triangle included;
// - normal: the unit shading normal turned to face the ray, in world space (0 for a miss);
// - albedo: the material's diffuse colour times its texture at the hit (0 for a miss);
// - prim: a colour hashed from the primitive's kind and index, the same in every render (black
//   for a miss, never black for a hit).
// Not for Aov::Color, which the shader renders.
Color aovSample(const World& world, const Ray& ray, Aov aov, RenderStats& stats);

// The colour that `prim` shows in the prim AOV.
Color primitiveColour(PrimRef prim);

}  // namespace raygrid

// A depth image made viewable for 8-bit formats: distances are far beyond [0, 1], so written as
// they are a PNG of depth would be all white. .pfm and .exr keep the distances themselves.
#pragma once

#include <cstddef>
#include <string>

#include "raygrid/io/image_io.h"  // isEightBitImagePath
#include "raygrid/scene/image.h"

namespace raygrid {

struct DepthRange {
  double nearest = 0, farthest = 0;
  std::size_t hits = 0;  // pixels whose ray hit something (finite depth)
};

// Maps every finite depth linearly from the nearest (1, white) to the farthest (kFarthestGrey)
// and a miss (infinite or NaN) to 0, so that the farthest hit still differs from no hit.
DepthRange mapDepthForDisplay(Image& image);

constexpr double kFarthestGrey = 0.2;

// The line that says how the depth was mapped.
std::string depthMappingNote(const std::string& path, const DepthRange& range);

}  // namespace raygrid

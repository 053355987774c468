// Packets in the renderer: eye rays of neighbouring pixels and their shadow rays traced 8 at a
// time give the image of one ray at a time, byte for byte, with glass or without, any threads.
#include <gtest/gtest.h>

#include <string>

#include "scene_builders.h"

using namespace raygrid;
using namespace raygrid::test;

namespace {

RenderedFile render(const std::string& path, bool packets, int threads, int spp, Aov aov = Aov::Color) {
  RenderSettings s;
  s.width = 61;  // partial tiles and partial packets
  s.height = 37;
  s.spp = spp;
  s.threads = threads;
  s.packets = packets;
  s.aov = aov;
  return renderFile(path, s);
}

void expectSameWithAndWithoutPackets(const std::string& path, int spp, Aov aov = Aov::Color) {
  const RenderedFile singles = render(path, false, 1, spp, aov);
  const RenderedFile packets = render(path, true, 1, spp, aov);
  EXPECT_TRUE(sameBytes(singles.image, packets.image)) << path;
  EXPECT_EQ(singles.stats.totalRays(), packets.stats.totalRays()) << path;
  EXPECT_TRUE(sameBytes(packets.image, render(path, true, 2, spp, aov).image)) << path;
}

}  // namespace

TEST(PacketRender, DefaultSceneWithGlassIsTheSameBytes) {
  expectSameWithAndWithoutPackets(std::string(RAYGRID_SOURCE_DIR) + "/scenes/default.ray", 2);
}

TEST(PacketRender, SceneWithoutGlassIsTheSameBytes) {
  expectSameWithAndWithoutPackets(std::string(RAYGRID_SHARED_SCENES) + "/spd/balls_size3.nff", 1);
}

TEST(PacketRender, DepthIsTheSameBytes) {
  expectSameWithAndWithoutPackets(std::string(RAYGRID_SHARED_SCENES) + "/spd/teapot_size6.nff", 1, Aov::Depth);
}

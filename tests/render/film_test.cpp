// The film's sums across a clear: a cleared tile reads as empty, and its next commit holds only
// the new samples, with the same bits as a commit onto a new film.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>

#include "raygrid/render/film.h"

using namespace raygrid;

namespace {

constexpr int kPixels = Film::kTileSize * Film::kTileSize;

void commitEverywhere(Film& film, const Color& colour, double weight) {
  Color colours[kPixels];
  double weights[kPixels];
  for (int i = 0; i < kPixels; ++i) {
    colours[i] = colour;
    weights[i] = weight;
  }
  for (int t = 0; t < film.tileCount(); ++t) film.commitTile(t, colours, weights);
}

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

}  // namespace

TEST(Film, AClearedTileReadsEmptyUntilItsNextCommit) {
  Film film(20, 18);  // 2 x 2 tiles, three of them partial
  commitEverywhere(film, Color(1.5), 2);
  film.clear();
  for (const Color& c : film.resolve().pixels) EXPECT_EQ(c.x, 0.0);
  for (const Color& c : film.weights().pixels) EXPECT_EQ(c.x, 0.0);
  Image kept;
  film.resolveChanged(kept);
  for (const Color& c : kept.pixels) EXPECT_EQ(c.x, 0.0);
}

TEST(Film, ACommitAfterAClearHoldsOnlyTheNewSums) {
  Film film(20, 18);
  commitEverywhere(film, Color(1.5), 2);
  film.clear();
  commitEverywhere(film, Color(3), 1);
  for (const Color& c : film.resolve().pixels) EXPECT_EQ(c.x, 3.0);
  for (const Color& c : film.weights().pixels) EXPECT_EQ(c.x, 1.0);
  commitEverywhere(film, Color(5), 1);  // the second commit adds
  for (const Color& c : film.resolve().pixels) EXPECT_EQ(c.x, 4.0);
  for (const Color& c : film.weights().pixels) EXPECT_EQ(c.x, 2.0);
}

TEST(Film, ACommitAfterAClearHasTheBitsOfOneOntoANewFilm) {
  // A sum of -0 lands as 0 + -0 = +0 on a new film; the same after a clear.
  Film fresh(20, 18), cleared(20, 18);
  commitEverywhere(cleared, Color(7), 3);
  cleared.clear();
  commitEverywhere(fresh, Color(-0.0), 1);
  commitEverywhere(cleared, Color(-0.0), 1);
  const Image a = fresh.resolve(), b = cleared.resolve();
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    EXPECT_EQ(bits(a.pixels[i].x), bits(b.pixels[i].x));
    EXPECT_EQ(bits(b.pixels[i].x), bits(0.0));
  }
}

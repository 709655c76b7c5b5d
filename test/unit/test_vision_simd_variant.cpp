// Which code path of the vision library this test executable runs: the SSE2 paths, or the
// portable scalar fallback (src/vision/simd.h); and the row scan of either against a plain scan.
// Linked into the ordinary vision tests and into their scalar copies (test/tests.cmake,
// CLN_EXPECT_SCALAR), so that a scalar copy that silently ran the SSE2 library (or the reverse)
// fails instead of testing the wrong code.

#include "ceiling_lamp_nav/vision/run_components.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <random>
#include <utility>
#include <vector>

using namespace ceiling_lamp_nav;

TEST(VisionCodePath, IsTheOneThisTestWasBuiltFor)
{
#if defined(CLN_EXPECT_SCALAR)
  EXPECT_FALSE(visionSimdEnabled()) << "a scalar test variant runs the SSE2 vision library";
#elif defined(__SSE2__) && !defined(CLN_FORCE_SCALAR)
  EXPECT_TRUE(visionSimdEnabled()) << "the x86-64 build lost its SSE2 paths";
#else
  EXPECT_FALSE(visionSimdEnabled()) << "no SSE2 here, yet the library claims to use it";
#endif
}

TEST(VisionCodePath, RunsOfARowWiderThanOneVectorAreExact)
{
  // 53 px: three 16-byte blocks and a scalar tail; runs start and end inside, across and on the
  // block boundaries, on both code paths.
  const int w = 53, h = 3;
  std::vector<uint8_t> px(static_cast<size_t>(w) * h, 10);
  for (int x : { 0, 15, 16, 17, 31, 32, 47, 48, 52 })
    px[static_cast<size_t>(w) + x] = 200;
  for (int x = 18; x < 31; ++x)
    px[static_cast<size_t>(w) + x] = 201;
  RunLabeler lab;
  lab.reserve(w, h);
  lab.label(GrayView{ px.data(), w, h, static_cast<size_t>(w) }, 100);
  std::vector<std::pair<int, int>> runs;
  for (const PixelRun& r : lab.runs())
  {
    EXPECT_EQ(r.y, 1);
    runs.emplace_back(r.x0, r.x1);
  }
  // 15, 16, 17, 18..30, 31, 32 are adjacent: one run 15..32
  const std::vector<std::pair<int, int>> want{ { 0, 1 }, { 15, 33 }, { 47, 49 }, { 52, 53 } };
  EXPECT_EQ(runs, want);
}

TEST(VisionCodePath, RunsOfRowsOfAnyWidthMatchAPlainScan)
{
  // Rows of 1..300 px (none, one and several 64-byte blocks, 16-byte blocks and a scalar tail):
  // long bright stretches (whole 64-byte blocks inside a run), dark stretches, single pixels and
  // runs on every block boundary, against a plain pixel-by-pixel scan.
  std::mt19937 rng(13);
  for (int w = 1; w <= 300; w += (w < 140 ? 1 : 7))
  {
    const int h = 6;
    std::vector<uint8_t> px(static_cast<size_t>(w) * h);
    for (int y = 0; y < h; ++y)
    {
      uint8_t* row = px.data() + static_cast<size_t>(y) * w;
      int x = 0;
      bool bright = (y % 2) == 1;
      while (x < w)
      {
        // stretch lengths 1..3, around a block (14..18, 62..66) or longer (up to 150)
        const int kind = static_cast<int>(rng() % 4);
        const int len = kind == 0 ? 1 + static_cast<int>(rng() % 3)
                        : kind == 1 ? 14 + static_cast<int>(rng() % 5)
                        : kind == 2 ? 62 + static_cast<int>(rng() % 5)
                                    : 1 + static_cast<int>(rng() % 150);
        for (int e = std::min(w, x + len); x < e; ++x)
          row[x] = static_cast<uint8_t>(bright ? 101 + rng() % 155 : rng() % 101);  // threshold 100
        bright = !bright;
      }
    }
    if (w >= 4)
      std::fill(px.begin(), px.begin() + w, uint8_t{ 255 });  // an all-bright row
    std::vector<std::array<int, 3>> want;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w;)
      {
        const uint8_t* row = px.data() + static_cast<size_t>(y) * w;
        if (row[x] <= 100)
        {
          ++x;
          continue;
        }
        const int x0 = x;
        while (x < w && row[x] > 100)
          ++x;
        want.push_back({ y, x0, x });
      }
    RunLabeler lab;
    lab.reserve(w, h);
    lab.label(GrayView{ px.data(), w, h, static_cast<size_t>(w) }, 100);
    std::vector<std::array<int, 3>> got;
    for (const PixelRun& r : lab.runs())
      got.push_back({ r.y, r.x0, r.x1 });
    ASSERT_EQ(got, want) << "width " << w;
  }
}

// Which code path of the vision library this test executable runs: the SSE2 paths, or the
// portable scalar fallback (src/vision/simd.h). Linked into the ordinary vision tests and into
// their scalar copies (test/tests.cmake, CLN_EXPECT_SCALAR), so that a scalar copy that silently
// ran the SSE2 library (or the reverse) fails instead of testing the wrong code.

#include "ceiling_lamp_nav/vision/run_components.h"

#include <gtest/gtest.h>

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

// RunLabeler against a plain pixel-by-pixel labelling (flood fill, 8-connected): every run (row,
// columns, component, next run of its component), every component (area, box, first and last
// run) and the components' order (by their first run), on random images of widths around the
// SSE2 scan's 16-, 64- and 128-byte blocks and its overlapping last block, with shapes that make
// the union-find join roots in both orders (U shapes, combs, staircases). Also linked against the
// scalar vision library (test_vision_run_labeler_scalar): both code paths give the same labels.

#include "ceiling_lamp_nav/vision/run_components.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{
struct Expected
{
  std::vector<PixelRun> runs;
  std::vector<RunComponent> components;
};

//! The labelling RunLabeler documents, pixel by pixel: components numbered in raster order of
//! their first pixel, runs in row order, each component's runs linked in row order.
Expected plainLabels(const std::vector<uint8_t>& px, int w, int h, int threshold)
{
  std::vector<int> label(px.size(), -1);
  std::vector<int> stack;
  int n = 0;
  for (int i = 0; i < w * h; ++i)
  {
    if (px[i] <= threshold || label[i] >= 0)
      continue;
    label[i] = n;
    stack.assign(1, i);
    while (!stack.empty())
    {
      const int p = stack.back();
      stack.pop_back();
      const int x = p % w, y = p / w;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
        {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= w || yy >= h)
            continue;
          const int q = yy * w + xx;
          if (px[q] > threshold && label[q] < 0)
          {
            label[q] = n;
            stack.push_back(q);
          }
        }
    }
    ++n;
  }
  Expected e;
  e.components.resize(n);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w;)
    {
      const int c = label[y * w + x];
      if (c < 0)
      {
        ++x;
        continue;
      }
      PixelRun r;
      r.y = y;
      r.x0 = x;
      while (x < w && label[y * w + x] == c)
        ++x;
      r.x1 = x;
      r.component = c;
      const int32_t idx = static_cast<int32_t>(e.runs.size());
      RunComponent& comp = e.components[c];
      if (comp.first_run < 0)
      {
        comp.first_run = idx;
        comp.x_min = r.x0;
        comp.x_max = r.x1 - 1;
        comp.y_min = y;
      }
      else
        e.runs[comp.last_run].next = idx;
      comp.last_run = idx;
      comp.x_min = std::min(comp.x_min, r.x0);
      comp.x_max = std::max(comp.x_max, r.x1 - 1);
      comp.y_max = y;
      comp.area += static_cast<uint32_t>(r.x1 - r.x0);
      e.runs.push_back(r);
    }
  // RunLabeler numbers components by their first run, plainLabels by their first pixel: the same
  // order (a component's first pixel starts its first run).
  return e;
}

void expectSame(const RunLabeler& lab, const Expected& e, const std::string& what)
{
  ASSERT_EQ(lab.runs().size(), e.runs.size()) << what;
  for (std::size_t i = 0; i < e.runs.size(); ++i)
  {
    const PixelRun &a = lab.runs()[i], &b = e.runs[i];
    ASSERT_TRUE(a.y == b.y && a.x0 == b.x0 && a.x1 == b.x1 && a.component == b.component && a.next == b.next)
        << what << ": run " << i << " is (y " << a.y << ", " << a.x0 << ".." << a.x1 << ", component " << a.component
        << ", next " << a.next << "), want (y " << b.y << ", " << b.x0 << ".." << b.x1 << ", component "
        << b.component << ", next " << b.next << ")";
  }
  ASSERT_EQ(lab.components().size(), e.components.size()) << what;
  for (std::size_t i = 0; i < e.components.size(); ++i)
  {
    const RunComponent &a = lab.components()[i], &b = e.components[i];
    ASSERT_TRUE(a.area == b.area && a.x_min == b.x_min && a.x_max == b.x_max && a.y_min == b.y_min &&
                a.y_max == b.y_max && a.first_run == b.first_run && a.last_run == b.last_run)
        << what << ": component " << i << " area " << a.area << " (want " << b.area << "), box " << a.x_min << ","
        << a.y_min << ".." << a.x_max << "," << a.y_max << " (want " << b.x_min << "," << b.y_min << ".." << b.x_max
        << "," << b.y_max << "), runs " << a.first_run << ".." << a.last_run << " (want " << b.first_run << ".."
        << b.last_run << ")";
  }
}

//! Random rectangles, single pixels and noise, plus a U shape, a comb and a staircase (their
//! parts meet only rows below where they start: roots joined later, in both orders).
std::vector<uint8_t> randomImage(std::mt19937& rng, int w, int h)
{
  std::vector<uint8_t> px(static_cast<size_t>(w) * h);
  for (uint8_t& p : px)
    p = static_cast<uint8_t>(rng() % 90);
  auto fill = [&](int x0, int y0, int x1, int y1) {
    for (int y = std::max(0, y0); y < std::min(h, y1); ++y)
      for (int x = std::max(0, x0); x < std::min(w, x1); ++x)
        px[static_cast<size_t>(y) * w + x] = static_cast<uint8_t>(120 + rng() % 136);
  };
  for (int k = 0; k < 6; ++k)
  {
    const int x = static_cast<int>(rng() % w), y = static_cast<int>(rng() % h);
    fill(x, y, x + 1 + static_cast<int>(rng() % 90), y + 1 + static_cast<int>(rng() % 12));
  }
  for (int k = 0; k < w * h / 40; ++k)
    px[rng() % px.size()] = 200;
  const int ux = static_cast<int>(rng() % w), uy = static_cast<int>(rng() % h);
  fill(ux, uy, ux + 2, uy + 8);            // U: left arm
  fill(ux + 9, uy, ux + 11, uy + 8);       // right arm
  fill(ux, uy + 8, ux + 11, uy + 9);       // bottom
  const int cx = static_cast<int>(rng() % w), cy = static_cast<int>(rng() % h);
  for (int t = 0; t < 8; ++t)
    fill(cx + 3 * t, cy, cx + 3 * t + 1, cy + 5);  // comb teeth
  fill(cx, cy + 5, cx + 24, cy + 6);              // its back
  const int sx = static_cast<int>(rng() % w), sy = static_cast<int>(rng() % h);
  for (int t = 0; t < 10; ++t)
    fill(sx - 3 * t, sy + t, sx - 3 * t + 2, sy + t + 1);  // staircase to the left, diagonal steps
  return px;
}
}  // namespace

TEST(RunLabelerExact, MatchesAPlainLabellingAtEveryWidthAroundTheBlocks)
{
  std::mt19937 rng(29);
  RunLabeler lab;
  lab.reserve(700, 60);  // reused for every image: nothing may carry over from the last one
  std::vector<int> widths;
  for (int w = 1; w <= 70; ++w)
    widths.push_back(w);
  for (int w : { 79, 80, 81, 95, 96, 97, 111, 112, 113, 127, 128, 129, 143, 144, 145, 176, 191, 192, 193, 255, 256,
                 257, 300, 319, 320, 321, 352, 383, 384, 385, 640, 700 })
    widths.push_back(w);
  for (int w : widths)
    for (int trial = 0; trial < 3; ++trial)
    {
      const int h = 1 + static_cast<int>(rng() % 60);
      const std::vector<uint8_t> px = randomImage(rng, w, h);
      const int threshold = 100 + static_cast<int>(rng() % 20);
      lab.label(GrayView{ px.data(), w, h, static_cast<size_t>(w) }, threshold);
      expectSame(lab, plainLabels(px, w, h, threshold),
                 "width " + std::to_string(w) + " height " + std::to_string(h) + " trial " + std::to_string(trial));
    }
}

TEST(RunLabelerExact, CheckerboardRowsFillTheRunBufferAndBrightRowsSpanEveryBlock)
{
  // the most runs a frame can have (every other pixel bright: (width + 1) / 2 a row), and rows
  // entirely bright (one run across every block), at widths around the blocks
  for (int w : { 1, 2, 15, 63, 64, 65, 127, 128, 129, 200 })
  {
    const int h = 5;
    std::vector<uint8_t> px(static_cast<size_t>(w) * h, 0);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        px[static_cast<size_t>(y) * w + x] = (y == 2 || (x + y) % 2 == 0) ? 255 : 0;
    RunLabeler lab;
    lab.reserve(w, h);
    lab.label(GrayView{ px.data(), w, h, static_cast<size_t>(w) }, 128);
    expectSame(lab, plainLabels(px, w, h, 128), "width " + std::to_string(w));
    if (w >= 2)
    {
      EXPECT_EQ(lab.components().size(), 1u) << "width " << w << ": a checkerboard is one 8-connected component";
    }
  }
}

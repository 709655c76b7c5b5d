#include "ceiling_lamp_nav/vision/run_components.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "simd.h"

namespace ceiling_lamp_nav
{

bool visionSimdEnabled()
{
  return CLN_VISION_SSE2 != 0;
}

void RunLabeler::reserve(int width, int height)
{
  width_ = width;
  height_ = height;
  // worst case: every other pixel bright
  const size_t max_runs = static_cast<size_t>(height) * static_cast<size_t>((width + 1) / 2);
  runs_.reserve(max_runs);
  parent_.resize(max_runs);
  comp_of_root_.resize(max_runs);
  components_.reserve(max_runs);
}

int32_t RunLabeler::find(int32_t i)
{
  while (parent_[i] != i)
  {
    parent_[i] = parent_[parent_[i]];  // path halving
    i = parent_[i];
  }
  return i;
}

namespace
{
#if CLN_VISION_SSE2
//! Appends the runs that bits 0 .. Bits-1 of m (bit k: pixel x + k is bright) end or start to
//! `runs`; in_run and start carry a run across calls (it may go on past bit Bits-1).
template <int Bits>
inline void emitRuns(uint64_t m, int x, int y, bool& in_run, int& start, std::vector<PixelRun>& runs)
{
  constexpr uint64_t full = Bits == 64 ? ~uint64_t{ 0 } : (uint64_t{ 1 } << Bits) - 1;
  for (;;)
  {
    if (in_run)
    {
      const uint64_t z = ~m & full;
      if (z == 0)
        return;
      const int b = __builtin_ctzll(z);
      PixelRun r;
      r.y = y;
      r.x0 = start;
      r.x1 = x + b;
      runs.push_back(r);
      in_run = false;
      m &= full << b;
    }
    if (m == 0)
      return;
    const int b = __builtin_ctzll(m);
    start = x + b;
    in_run = true;
    m |= (uint64_t{ 1 } << b) - 1;
  }
}

//! The SSE2 part of extractRow(): 64 bytes at a time (a block entirely dark outside a run, or
//! entirely bright inside one, is passed over with one test), then 16 at a time; returns where
//! it stopped (the scalar code does the rest of the row).
inline int extractRowSse2(const uint8_t* p, int width, int y, int threshold, bool& in_run, int& start,
                          std::vector<PixelRun>& runs)
{
  // v > t  <=>  max(v, t+1) == v ; threshold < 255 here
  const __m128i t1 = _mm_set1_epi8(static_cast<char>(threshold + 1));
  auto load = [p](int at) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + at)); };
  auto bright = [t1](__m128i v) {
    return static_cast<uint64_t>(static_cast<uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(v, t1), v))));
  };
  int x = 0;
  for (; x + 64 <= width; x += 64)
  {
    const __m128i v0 = load(x), v1 = load(x + 16), v2 = load(x + 32), v3 = load(x + 48);
    if (!in_run && bright(_mm_max_epu8(_mm_max_epu8(v0, v1), _mm_max_epu8(v2, v3))) == 0)
      continue;  // 64 dark bytes: the common case
    if (in_run && bright(_mm_min_epu8(_mm_min_epu8(v0, v1), _mm_min_epu8(v2, v3))) == 0xFFFFu)
      continue;  // inside a lamp
    emitRuns<64>(bright(v0) | bright(v1) << 16 | bright(v2) << 32 | bright(v3) << 48, x, y, in_run, start, runs);
  }
  for (; x + 16 <= width; x += 16)
  {
    const uint64_t m = bright(load(x));
    if ((!in_run && m == 0) || (in_run && m == 0xFFFFu))
      continue;
    emitRuns<16>(m, x, y, in_run, start, runs);
  }
  return x;
}
#endif

//! Appends the runs of one row (values > threshold) to `runs`.
inline void extractRow(const uint8_t* p, int width, int y, int threshold, std::vector<PixelRun>& runs)
{
  bool in_run = false;
  int start = 0;
  int x = 0;
#if CLN_VISION_SSE2
  x = extractRowSse2(p, width, y, threshold, in_run, start, runs);
#endif
  // the scalar fallback, and the tail of the row
  for (; x < width; ++x)
  {
    const bool bright = p[x] > threshold;
    if (bright && !in_run)
    {
      start = x;
      in_run = true;
    }
    else if (!bright && in_run)
    {
      PixelRun r;
      r.y = y;
      r.x0 = start;
      r.x1 = x;
      runs.push_back(r);
      in_run = false;
    }
  }
  if (in_run)
  {
    PixelRun r;
    r.y = y;
    r.x0 = start;
    r.x1 = width;
    runs.push_back(r);
  }
}
}  // namespace

void RunLabeler::label(const GrayView& image, int threshold)
{
  if (image.width > width_ || image.height > height_)
    throw std::invalid_argument("RunLabeler::label: image " + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + " larger than reserved " + std::to_string(width_) +
                                "x" + std::to_string(height_));
  runs_.clear();
  components_.clear();
  if (threshold >= 255)
    return;
  threshold = std::max(threshold, -1);
  size_t prev_begin = 0, prev_end = 0;
  for (int y = 0; y < image.height; ++y)
  {
    const size_t cur_begin = runs_.size();
    extractRow(image.row(y), image.width, y, threshold, runs_);
    const size_t cur_end = runs_.size();
    size_t j = prev_begin;
    for (size_t i = cur_begin; i < cur_end; ++i)
    {
      parent_[i] = static_cast<int32_t>(i);
      const PixelRun& r = runs_[i];
      // 8-connected: a previous-row run touches [x0-1, x1] (x1 exclusive => pixel x1 is the diagonal)
      while (j < prev_end && runs_[j].x1 < r.x0)
        ++j;
      int32_t a = static_cast<int32_t>(i);  // the root of run i's set (only this loop joins it)
      for (size_t k = j; k < prev_end && runs_[k].x0 <= r.x1; ++k)
      {
        const int32_t b = find(static_cast<int32_t>(k));
        if (a != b)
        {
          // the earlier run stays root so that roots are the first run of their component
          if (a < b)
            parent_[b] = a;
          else
          {
            parent_[a] = b;
            a = b;
          }
        }
      }
    }
    prev_begin = cur_begin;
    prev_end = cur_end;
  }
  // Components in order of their first run (top to bottom), with their run lists.
  for (size_t i = 0; i < runs_.size(); ++i)
  {
    PixelRun& r = runs_[i];
    // A run's parent is an earlier run (joins keep the earlier root), already pointing at its
    // root: one look-up per run, and every run points at its root afterwards.
    const int32_t up = parent_[i];
    const int32_t root = up == static_cast<int32_t>(i) ? up : parent_[up];
    parent_[i] = root;
    int32_t c;
    if (root == static_cast<int32_t>(i))
    {
      c = static_cast<int32_t>(components_.size());
      comp_of_root_[i] = c;
      RunComponent comp;
      comp.x_min = r.x0;
      comp.x_max = r.x1 - 1;
      comp.y_min = comp.y_max = r.y;
      comp.first_run = comp.last_run = static_cast<int32_t>(i);
      components_.push_back(comp);
    }
    else
    {
      c = comp_of_root_[root];
      RunComponent& comp = components_[c];
      runs_[comp.last_run].next = static_cast<int32_t>(i);
      comp.last_run = static_cast<int32_t>(i);
      comp.x_min = std::min(comp.x_min, r.x0);
      comp.x_max = std::max(comp.x_max, r.x1 - 1);
      comp.y_max = std::max(comp.y_max, r.y);
    }
    r.component = c;
    components_[c].area += static_cast<uint32_t>(r.x1 - r.x0);
  }
}

}  // namespace ceiling_lamp_nav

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
//! Appends the runs of one row (values > threshold) to `runs`.
inline void extractRow(const uint8_t* p, int width, int y, int threshold, std::vector<PixelRun>& runs)
{
  bool in_run = false;
  int start = 0;
  int x = 0;
#if CLN_VISION_SSE2
  // v > t  <=>  max(v, t+1) == v ; threshold < 255 here
  const __m128i t1 = _mm_set1_epi8(static_cast<char>(threshold + 1));
  auto load = [p](int at) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + at)); };
  for (; x + 16 <= width; x += 16)
  {
    if (!in_run && x + 64 <= width)
    {
      // four dark blocks at once (the brightest of 64 bytes not above the threshold)
      const __m128i hi = _mm_max_epu8(_mm_max_epu8(load(x), load(x + 16)), _mm_max_epu8(load(x + 32), load(x + 48)));
      if (_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(hi, t1), hi)) == 0)
      {
        x += 48;
        continue;
      }
    }
    const __m128i v = load(x);
    uint32_t m = static_cast<uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(v, t1), v)));
    if (!in_run && m == 0)
      continue;  // a dark block: the common case
    if (in_run && m == 0xFFFFu)
      continue;  // inside a lamp
    for (;;)
    {
      if (in_run)
      {
        const uint32_t z = ~m & 0xFFFFu;
        if (z == 0)
          break;
        const int b = __builtin_ctz(z);
        PixelRun r;
        r.y = y;
        r.x0 = start;
        r.x1 = x + b;
        runs.push_back(r);
        in_run = false;
        m &= 0xFFFFu << b;
      }
      if (m == 0)
        break;
      const int b = __builtin_ctz(m);
      start = x + b;
      in_run = true;
      m |= (1u << b) - 1u;
    }
  }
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

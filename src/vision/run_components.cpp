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
  runs_.resize(max_runs);  // label() writes runs into it without a size check
  parent_.resize(max_runs);
  comp_of_root_.resize(max_runs);
  components_.reserve(max_runs);
}

inline int32_t RunLabeler::find(int32_t i)
{
  // the common case: i's parent is its root (runs are made pointing at their root)
  const int32_t up = parent_[i];
  if (parent_[up] == up)
    return up;
  while (parent_[i] != i)
  {
    parent_[i] = parent_[parent_[i]];  // path halving
    i = parent_[i];
  }
  return i;
}

namespace
{
//! Writes the run x0 .. x1-1 of row y at `out` and moves `out` on (its component and next are
//! set by label()'s last pass).
inline void addRun(PixelRun*& out, int y, int x0, int x1)
{
  out->y = y;
  out->x0 = x0;
  out->x1 = x1;
  ++out;
}

#if CLN_VISION_SSE2
//! Writes the runs that the bits of m under the mask `full` (bit k: pixel x + k is bright; the
//! bits of m above it clear) end or start at `out`; in_run and start carry a run across calls (it
//! may go on past the mask's last bit).
inline void emitRunsMasked(uint64_t m, uint64_t full, int x, int y, bool& in_run, int& start, PixelRun*& out)
{
  for (;;)
  {
    if (in_run)
    {
      const uint64_t z = ~m & full;
      if (z == 0)
        return;
      const int b = __builtin_ctzll(z);
      addRun(out, y, start, x + b);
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

//! emitRunsMasked over bits 0 .. Bits-1 (the mask a constant: the loop is specialized for it).
template <int Bits>
inline void emitRuns(uint64_t m, int x, int y, bool& in_run, int& start, PixelRun*& out)
{
  constexpr uint64_t full = Bits == 64 ? ~uint64_t{ 0 } : (uint64_t{ 1 } << Bits) - 1;
  emitRunsMasked(m, full, x, y, in_run, start, out);
}

//! emitRunsMasked over bits 0 .. bits-1, the width known only at run time (0 < bits < 64).
inline void emitRunsTail(uint64_t m, int bits, int x, int y, bool& in_run, int& start, PixelRun*& out)
{
  emitRunsMasked(m, (uint64_t{ 1 } << bits) - 1, x, y, in_run, start, out);
}

//! The SSE2 part of extractRow(): 128 bytes at a time (outside a run, 128 dark bytes are passed
//! over with one test; otherwise each 64-byte half as in scanBlock64), then one more 64-byte
//! block, and the row's last width % 64 bytes as one 64-byte block ending at the row's end (the
//! bytes already scanned shifted out). Rows narrower than 64 bytes go 16 at a time; returns
//! where it stopped (the scalar code does the rest of such a row).
inline int extractRowSse2(const uint8_t* p, int width, int y, int threshold, bool& in_run, int& start,
                          PixelRun*& out)
{
  // v > t  <=>  max(v, t+1) == v ; threshold < 255 here
  const __m128i t1 = _mm_set1_epi8(static_cast<char>(threshold + 1));
  auto load = [p](int at) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + at)); };
  auto bright = [t1](__m128i v) {
    return static_cast<uint64_t>(static_cast<uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(v, t1), v))));
  };
  // One 64-byte block at x: passed over when dark outside a run or bright inside one.
  auto block64 = [&](__m128i v0, __m128i v1, __m128i v2, __m128i v3, int x) {
    if (!in_run && bright(_mm_max_epu8(_mm_max_epu8(v0, v1), _mm_max_epu8(v2, v3))) == 0)
      return;
    if (in_run && bright(_mm_min_epu8(_mm_min_epu8(v0, v1), _mm_min_epu8(v2, v3))) == 0xFFFFu)
      return;  // inside a lamp
    emitRuns<64>(bright(v0) | bright(v1) << 16 | bright(v2) << 32 | bright(v3) << 48, x, y, in_run, start, out);
  };
  int x = 0;
  if (width < 64)
  {
    for (; x + 16 <= width; x += 16)
    {
      const uint64_t m = bright(load(x));
      if ((!in_run && m == 0) || (in_run && m == 0xFFFFu))
        continue;
      emitRuns<16>(m, x, y, in_run, start, out);
    }
    return x;
  }
  for (; x + 128 <= width; x += 128)
  {
    const __m128i v0 = load(x), v1 = load(x + 16), v2 = load(x + 32), v3 = load(x + 48);
    const __m128i v4 = load(x + 64), v5 = load(x + 80), v6 = load(x + 96), v7 = load(x + 112);
    if (!in_run && bright(_mm_max_epu8(_mm_max_epu8(_mm_max_epu8(v0, v1), _mm_max_epu8(v2, v3)),
                                       _mm_max_epu8(_mm_max_epu8(v4, v5), _mm_max_epu8(v6, v7)))) == 0)
      continue;  // 128 dark bytes: the common case
    block64(v0, v1, v2, v3, x);
    block64(v4, v5, v6, v7, x + 64);
  }
  if (x + 64 <= width)
  {
    block64(load(x), load(x + 16), load(x + 32), load(x + 48), x);
    x += 64;
  }
  if (x < width)
  {
    // the last bits = width - x < 64 bytes: the top bits of the 64-byte block ending at width
    const int bits = width - x, at = width - 64;
    const uint64_t m = (bright(load(at)) | bright(load(at + 16)) << 16 | bright(load(at + 32)) << 32 |
                        bright(load(at + 48)) << 48) >>
                       (64 - bits);
    if (in_run ? m != (uint64_t{ 1 } << bits) - 1 : m != 0)
      emitRunsTail(m, bits, x, y, in_run, start, out);
  }
  return width;
}
#endif

//! Writes the runs of one row (values > threshold) at `out` (at most (width + 1) / 2 of them).
inline void extractRow(const uint8_t* p, int width, int y, int threshold, PixelRun*& out)
{
  bool in_run = false;
  int start = 0;
  int x = 0;
#if CLN_VISION_SSE2
  x = extractRowSse2(p, width, y, threshold, in_run, start, out);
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
      addRun(out, y, start, x);
      in_run = false;
    }
  }
  if (in_run)
  {
    addRun(out, y, start, width);
  }
}
}  // namespace

void RunLabeler::label(const GrayView& image, int threshold)
{
  if (image.width > width_ || image.height > height_)
    throw std::invalid_argument("RunLabeler::label: image " + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + " larger than reserved " + std::to_string(width_) +
                                "x" + std::to_string(height_));
  n_runs_ = 0;
  components_.clear();
  if (threshold >= 255)
    return;
  threshold = std::max(threshold, -1);
  size_t prev_begin = 0, prev_end = 0;
  for (int y = 0; y < image.height; ++y)
  {
    const size_t cur_begin = n_runs_;
    PixelRun* out = runs_.data() + cur_begin;
    extractRow(image.row(y), image.width, y, threshold, out);
    const size_t cur_end = static_cast<size_t>(out - runs_.data());
    n_runs_ = cur_end;
    size_t k = prev_begin;
    for (size_t i = cur_begin; i < cur_end; ++i)
    {
      // 8-connected: a previous-row run touches [x0-1, x1] (x1 exclusive => pixel x1 is the
      // diagonal). Both rows' runs are sorted and disjoint: one walk over the two lists.
      const int32_t x0 = runs_[i].x0, x1 = runs_[i].x1;
      while (k < prev_end && runs_[k].x1 < x0)
        ++k;
      int32_t a = static_cast<int32_t>(i);  // the root of run i's set (only this loop joins it)
      while (k < prev_end && runs_[k].x0 <= x1)
      {
        const int32_t b = find(static_cast<int32_t>(k));
        // the earlier run stays root, so that a root is the first run of its component
        if (a < b)
          parent_[b] = a;
        else if (b < a)
        {
          if (a != static_cast<int32_t>(i))
            parent_[a] = b;
          a = b;
        }
        if (runs_[k].x1 > x1)
          break;  // run k reaches past run i: it may touch the next run of this row too
        ++k;
      }
      parent_[i] = a;
    }
    prev_begin = cur_begin;
    prev_end = cur_end;
  }
  // Components in order of their first run (top to bottom), with their run lists.
  for (size_t i = 0; i < n_runs_; ++i)
  {
    PixelRun& r = runs_[i];
    r.next = -1;  // until the component's next run, if any, links itself here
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
      comp.y_max = r.y;  // runs in row order
    }
    r.component = c;
    components_[c].area += static_cast<uint32_t>(r.x1 - r.x0);
  }
}

}  // namespace ceiling_lamp_nav

#include "ceiling_lamp_nav/vision/lamp_detector.h"

#include "ceiling_lamp_nav/vision/lens_tables.h"
#include "ceiling_lamp_nav/vision/run_components.h"
#include "ceiling_lamp_nav/vision/shape_recovery.h"
#include "simd.h"

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace ceiling_lamp_nav
{

namespace
{
//! The ends of the empty span (px): far right and far left of any image (LampDetector refuses
//! images wider than an int16), the largest and smallest int16.
constexpr int kNoSpanA = std::numeric_limits<int16_t>::max();
constexpr int kNoSpanB = std::numeric_limits<int16_t>::min();

//! Pixels a .. b (inclusive) of one row; empty when a > b. Every empty span the span passes
//! write is Span() (a far right, b far left of any image), so that the smallest a and the
//! largest b of some rows are those of their non-empty spans with no test of their own (dilation,
//! row hull), and an empty row among them makes an erosion empty.
struct Span
{
  int a = kNoSpanA;
  int b = kNoSpanB;
  bool empty() const { return a > b; }
  bool contains(int x) const { return x >= a && x <= b; }
};

//! One span per row of the frame, as two int16 arrays (the span passes read eight rows at a
//! time with SSE2); rows outside the window being measured hold whatever an earlier window left.
struct SpanRows
{
  std::vector<int16_t> a, b;
  void assign(std::size_t rows)
  {
    a.assign(rows, static_cast<int16_t>(kNoSpanA));
    b.assign(rows, static_cast<int16_t>(kNoSpanB));
  }
  Span operator[](int y) const { return Span{ a[y], b[y] }; }
  void set(int y, const Span& s)
  {
    a[y] = static_cast<int16_t>(s.a);
    b[y] = static_cast<int16_t>(s.b);
  }
};

//! One end of a row span: row y, column x.
struct RowPoint
{
  int y = 0, x = 0;
};

//! first[x] = the first of rows from .. to (Step +1 or -1) whose span contains x, for every x of
//! the spans' union; other entries are left as they are (the caller sets them to a value no
//! row beats: past the last row). Rows are visited in order, keeping an interval [ua, ub] of
//! columns already set: only the part of a span outside it is written, so a blob costs its
//! rows and its width, not its area.
template <int Step>
void firstRowCovering(const SpanRows& spans, int from, int to, std::vector<int>& first)
{
  int ua = 1, ub = 0;  // empty
  for (int y = from; y != to + Step; y += Step)
  {
    const Span s = spans[y];
    if (s.empty())
      continue;
    if (ua > ub)
    {
      for (int x = s.a; x <= s.b; ++x)
        first[x] = y;
      ua = s.a;
      ub = s.b;
      continue;
    }
    // columns outside [ua, ub] may still be unset, or set by an earlier disjoint span
    auto take = [&](int x) { first[x] = Step > 0 ? std::min(first[x], y) : std::max(first[x], y); };
    if (s.a < ua)
      for (int x = s.a, e = std::min(s.b, ua - 1); x <= e; ++x)
        take(x);
    if (s.b > ub)
      for (int x = std::max(s.a, ub + 1); x <= s.b; ++x)
        take(x);
    if (s.a <= ub + 1 && s.b >= ua - 1)
    {
      ua = std::min(ua, s.a);
      ub = std::max(ub, s.b);
    }
  }
}

//! The span operations of one row, on ints: the scalar twin of the SSE2 lanes below (which do
//! the same with saturating int16 arithmetic: both give the same spans, every empty one Span()).
//! Erosion of rows ys .. ys + n - 1 (radius r): their largest a and smallest b moved inward by r.
inline Span erodedRow(const SpanRows& src, int ys, int n, int r)
{
  int a = src.a[ys], b = src.b[ys];
  for (int k = 1; k < n; ++k)
  {
    a = std::max<int>(a, src.a[ys + k]);
    b = std::min<int>(b, src.b[ys + k]);
  }
  a += r;
  b -= r;
  return a <= b ? Span{ a, b } : Span();
}

//! Dilation of rows ys .. ys + n - 1 (radius r), clipped to [0, width).
inline Span dilatedRow(const SpanRows& src, int ys, int n, int r, int width)
{
  int a = src.a[ys], b = src.b[ys];
  for (int k = 1; k < n; ++k)
  {
    a = std::min<int>(a, src.a[ys + k]);
    b = std::max<int>(b, src.b[ys + k]);
  }
  a = std::max(0, a - r);
  b = std::min(width - 1, b + r);
  return a <= b ? Span{ a, b } : Span();
}

#if CLN_VISION_SSE2
inline __m128i load8(const int16_t* p)
{
  return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
}

inline void store8(int16_t* p, __m128i v)
{
  _mm_storeu_si128(reinterpret_cast<__m128i*>(p), v);
}

//! Rows whose a > b become Span() (kNoSpanA, kNoSpanB), eight at a time.
inline void storeSpans8(SpanRows& dst, int y, __m128i a, __m128i b)
{
  const __m128i empty = _mm_cmpgt_epi16(a, b);
  store8(dst.a.data() + y, _mm_or_si128(_mm_andnot_si128(empty, a), _mm_and_si128(empty, _mm_set1_epi16(kNoSpanA))));
  store8(dst.b.data() + y, _mm_or_si128(_mm_andnot_si128(empty, b), _mm_and_si128(empty, _mm_set1_epi16(kNoSpanB))));
}

//! Rows y .. y + 7 of the erosion (Erode) or the clipped dilation of src, radius r (R > 0: a
//! compile-time r), from its rows y - r .. y + 7 + r.
template <bool Erode, int R>
inline void morphRows8(const SpanRows& src, SpanRows& dst, int y, int r, __m128i vr, __m128i clip)
{
  if (R > 0)
    r = R;
  const int16_t *pa = src.a.data() + (y - r), *pb = src.b.data() + (y - r);
  __m128i a = load8(pa), b = load8(pb);
  for (int k = 1; k <= 2 * r; ++k)
  {
    a = Erode ? _mm_max_epi16(a, load8(pa + k)) : _mm_min_epi16(a, load8(pa + k));
    b = Erode ? _mm_min_epi16(b, load8(pb + k)) : _mm_max_epi16(b, load8(pb + k));
  }
  if (Erode)
    storeSpans8(dst, y, _mm_adds_epi16(a, vr), _mm_subs_epi16(b, vr));
  else
    storeSpans8(dst, y, _mm_max_epi16(_mm_subs_epi16(a, vr), _mm_setzero_si128()),
                _mm_min_epi16(_mm_adds_epi16(b, vr), clip));
}
#endif

//! Rows y0 .. y1 of the erosion (Erode) or dilation of src, each from its rows y - r .. y + r
//! (all within the window): eight rows at a time with SSE2 (the last eight overlapping the ones
//! before, dst != src), one at a time in the scalar code.
template <bool Erode, int R>
void morphMiddle(const SpanRows& src, SpanRows& dst, int r, int y0, int y1, int width)
{
  int y = y0;
#if CLN_VISION_SSE2
  if (y1 - y0 + 1 >= 8)
  {
    const __m128i vr = _mm_set1_epi16(static_cast<int16_t>(r)), clip = _mm_set1_epi16(static_cast<int16_t>(width - 1));
    for (;; y += 8)
    {
      y = std::min(y, y1 - 7);
      morphRows8<Erode, R>(src, dst, y, r, vr, clip);
      if (y == y1 - 7)
        return;
    }
  }
#endif
  for (; y <= y1; ++y)
    dst.set(y, Erode ? erodedRow(src, y - r, 2 * r + 1, r) : dilatedRow(src, y - r, 2 * r + 1, r, width));
}

//! Chessboard erosion of a row-convex set given as one span per row (rows lo..hi); rows
//! outside lo..hi count as empty (so rows within r of lo or hi are empty).
template <int R>
void erodeSpansR(const SpanRows& src, SpanRows& dst, int r, int lo, int hi)
{
  if (R > 0)
    r = R;
  const int y0 = lo + r, y1 = hi - r;  // the rows whose 2r + 1 rows all lie within lo..hi
  for (int y = lo; y <= hi && y < y0; ++y)
    dst.set(y, Span());
  morphMiddle<true, R>(src, dst, r, y0, y1, 0);
  for (int y = std::max(y0, y1 + 1); y <= hi; ++y)
    dst.set(y, Span());
}

//! Radius 1 and 2 (every fixed radius of the detector) with the loop over their rows unrolled.
void erodeSpans(const SpanRows& src, SpanRows& dst, int r, int lo, int hi)
{
  if (r == 1)
    erodeSpansR<1>(src, dst, r, lo, hi);
  else if (r == 2)
    erodeSpansR<2>(src, dst, r, lo, hi);
  else
    erodeSpansR<0>(src, dst, r, lo, hi);
}

//! Chessboard dilation (as the row-wise hull) of a span set, clipped to [0, width); rows
//! outside lo..hi count as empty.
template <int R>
void dilateSpansR(const SpanRows& src, SpanRows& dst, int r, int lo, int hi, int width)
{
  if (R > 0)
    r = R;
  const int y0 = lo + r, y1 = hi - r;  // the rows whose 2r + 1 rows all lie within lo..hi
  for (int y = lo; y <= hi && y < y0; ++y)
  {
    const int e = std::min(hi, y + r);
    dst.set(y, dilatedRow(src, lo, e - lo + 1, r, width));
  }
  morphMiddle<false, R>(src, dst, r, y0, y1, width);
  for (int y = std::max(y0, y1 + 1); y <= hi; ++y)
  {
    const int s = std::max(lo, y - r);
    dst.set(y, dilatedRow(src, s, hi - s + 1, r, width));
  }
}

void dilateSpans(const SpanRows& src, SpanRows& dst, int r, int lo, int hi, int width)
{
  if (r == 1)
    dilateSpansR<1>(src, dst, r, lo, hi, width);
  else if (r == 2)
    dilateSpansR<2>(src, dst, r, lo, hi, width);
  else
    dilateSpansR<0>(src, dst, r, lo, hi, width);
}

//! dst[y] = dst[y] intersected with src[y] for rows lo..hi (every empty result Span()).
void intersectSpans(const SpanRows& src, SpanRows& dst, int lo, int hi)
{
  int y = lo;
#if CLN_VISION_SSE2
  if (hi - lo + 1 >= 8)
    for (;; y += 8)
    {
      y = std::min(y, hi - 7);  // the last eight overlap the ones before: the same result again
      storeSpans8(dst, y, _mm_max_epi16(load8(dst.a.data() + y), load8(src.a.data() + y)),
                  _mm_min_epi16(load8(dst.b.data() + y), load8(src.b.data() + y)));
      if (y == hi - 7)
        return;
    }
#endif
  for (; y <= hi; ++y)
  {
    const Span s{ std::max<int>(dst.a[y], src.a[y]), std::min<int>(dst.b[y], src.b[y]) };
    dst.set(y, s.empty() ? Span() : s);
  }
}

//! dst = src opened (chessboard erosion, then dilation, radius r; src itself when r = 0), clipped
//! to src; `scratch` receives the erosion.
void openSpans(const SpanRows& src, SpanRows& scratch, SpanRows& dst, int r, int lo, int hi, int width)
{
  if (r > 0)
  {
    erodeSpans(src, scratch, r, lo, hi);
    dilateSpans(scratch, dst, r, lo, hi, width);
    intersectSpans(src, dst, lo, hi);
  }
  else
    for (int y = lo; y <= hi; ++y)
      dst.set(y, src[y]);
}

//! Least-squares plane I = p0 + p1 x + p2 y over samples (x, y relative to a reference); plain
//! sums, this runs for every ring pixel.
struct PlaneFit
{
  PlaneFit() = default;
  //! From the sums (n, X, Y, XX, XY, YY, V, XV, YV) of doubled coordinates (X = 2x, Y = 2y:
  //! integers, the window centre lies on a whole or half pixel) and grey levels. Every sum is an
  //! integer well below 2^53, exact in a double, so this gives bit for bit what plain double sums
  //! of x, y, x^2 ... would.
  explicit PlaneFit(const double s[9])
    : n(s[0]), sx(0.5 * s[1]), sy(0.5 * s[2]), sxx(0.25 * s[3]), sxy(0.25 * s[4]), syy(0.25 * s[5]), sv(s[6])
    , sxv(0.5 * s[7]), syv(0.5 * s[8])
  {
  }
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0, sv = 0, sxv = 0, syv = 0;
  Eigen::Vector3d solve() const
  {
    if (n < 1.0)
      return Eigen::Vector3d::Zero();
    const double mean = sv / n;
    Eigen::Matrix3d A;
    A << n, sx, sy, sx, sxx, sxy, sy, sxy, syy;
    const Eigen::Vector3d b(sv, sxv, syv);
    if (n < 12.0 || std::abs(A.determinant()) < 1e-9 * n * n * n)
      return Eigen::Vector3d(mean, 0.0, 0.0);
    const Eigen::Vector3d p = A.inverse() * b;
    return p.allFinite() ? p : Eigen::Vector3d(mean, 0.0, 0.0);
  }
};

//! The samples of one ring (lamp or background): for each pixel its position doubled and
//! relative to the window centre (X = 2 (x - xc), an integer since the centre lies on a whole or
//! half pixel; |X| < the image size, which fits in 16 bits) and its grey level V, as int16 in
//! separate arrays (the plane fit reads them eight at a time). Buffers sized once (build()) for
//! a whole frame: samples are written, never pushed.
struct Ring
{
  std::vector<int16_t> X, Y, V;
  std::size_t n = 0;
  int bound = 256;  //!< above every |X|, |Y| and V of the samples (px, grey levels)
  std::array<uint32_t, 256> hist{};  //!< grey levels of the n samples
};

//! Windows whose width + height reach these many px sample their rings at every second
//! (every fourth) pixel, see ringStride().
constexpr int kRingStrideFrom = 200;
constexpr int kRingStride4From = 250;

//! Rows lo..hi and columns wx0..wx1 around one component (its bounding box grown by 4 px,
//! clipped to the image); (xc, yc) is the origin of its level planes (raw px).
struct Window
{
  int lo, hi, wx0, wx1;
  int ww;  //!< wx1 - wx0 + 1
  double xc, yc;
};

Window componentWindow(const RunComponent& comp, int W, int H)
{
  const int pad = 4;
  Window win;
  win.lo = std::max(0, comp.y_min - pad);
  win.hi = std::min(H - 1, comp.y_max + pad);
  win.wx0 = std::max(0, comp.x_min - pad);
  win.wx1 = std::min(W - 1, comp.x_max + pad);
  win.ww = win.wx1 - win.wx0 + 1;
  win.xc = 0.5 * (win.wx0 + win.wx1);
  win.yc = 0.5 * (win.lo + win.hi);
  return win;
}

//! Every how many pixels (1, 2 or 4; along each row, staggered from row to row) the level
//! planes sample their rings: the rings of a large lamp hold thousands of pixels, far more than
//! a plane of three parameters needs (every fourth pixel moves the BM_Pipeline accuracy
//! counters by under 5 %); small lamps (176x144) keep every pixel, where the planes of thin
//! rings need them.
int ringStride(const Window& win)
{
  const int size = win.ww + (win.hi - win.lo + 1);
  return size >= kRingStride4From ? 4 : size >= kRingStrideFrom ? 2 : 1;
}

bool anySpan(const SpanRows& spans, const Window& win)
{
  bool any = false;
  for (int y = win.lo; y <= win.hi && !any; ++y)
    any = !spans[y].empty();
  return any;
}

//! Local lamp level L and background level B (grey levels), each a plane p0 + p1 x + p2 y over
//! raw px relative to the window's (xc, yc).
struct Levels
{
  Eigen::Vector3d lamp = Eigen::Vector3d(255.0, 0, 0);
  Eigen::Vector3d background = Eigen::Vector3d(0, 0, 0);
};

//! Sums over one lamp in the rectified frame, about `ref` (the rectified position of the
//! component's bounding-box centre).
struct RegionMoments
{
  Point2d ref;
  double m0 = 0, mu = 0, mv = 0, muu = 0, muv = 0, mvv = 0;  //!< coverage x rectified area
  double y0 = 0, yu = 0, yv = 0;  //!< luminance x rectified area over the detection mask (eq. 6)
  bool partial = false;           //!< the outline touches the image border or the valid edge
};

//! The visible part of a partial lamp in the frame of its moment axis (a along, b across, origin
//! at the moment centre): extent of the outline points, mean position of the cut points.
struct VisiblePart
{
  double c = 1.0, s = 0.0;  //!< cos, sin of the axis angle
  double amin = 1e9, amax = -1e9, bmin = 1e9, bmax = -1e9;
  double ca = 0.0, cb = 0.0;
  //! extent of the cut points along and across the axis (none: empty ranges)
  double ca_min = 1e9, ca_max = -1e9, cb_min = 1e9, cb_max = -1e9;
};

//! sum[0..2] = the sums over n pixels of I J, I J u, I J v (grey level x rectified area, J and
//! J u, J v from the lens tables), in four float lanes (SSE2, or the scalar code doing the same
//! additions in the same order, so both give the same sums); one row of a lamp, then added up
//! in double by the caller.
void luminanceRowSums(const uint8_t* px, const float* jac, const float* ju, const float* jv, int n, float sum[3])
{
  int k = 0;
#if CLN_VISION_SSE2
  __m128 a0 = _mm_setzero_ps(), a1 = _mm_setzero_ps(), a2 = _mm_setzero_ps();
  const __m128i zero = _mm_setzero_si128();
  auto add = [&](__m128 I, int at) {
    a0 = _mm_add_ps(a0, _mm_mul_ps(I, _mm_loadu_ps(jac + at)));
    a1 = _mm_add_ps(a1, _mm_mul_ps(I, _mm_loadu_ps(ju + at)));
    a2 = _mm_add_ps(a2, _mm_mul_ps(I, _mm_loadu_ps(jv + at)));
  };
  for (; k + 8 <= n; k += 8)  // eight pixels from one load, added as two steps of four
  {
    const __m128i w = _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(px + k)), zero);
    add(_mm_cvtepi32_ps(_mm_unpacklo_epi16(w, zero)), k);
    add(_mm_cvtepi32_ps(_mm_unpackhi_epi16(w, zero)), k + 4);
  }
  for (; k + 4 <= n; k += 4)
  {
    int32_t q;
    std::memcpy(&q, px + k, 4);
    const __m128i b = _mm_unpacklo_epi16(_mm_unpacklo_epi8(_mm_cvtsi32_si128(q), zero), zero);
    add(_mm_cvtepi32_ps(b), k);
  }
  float l0[4], l1[4], l2[4];
  _mm_storeu_ps(l0, a0);
  _mm_storeu_ps(l1, a1);
  _mm_storeu_ps(l2, a2);
#else
  float l0[4] = { 0, 0, 0, 0 }, l1[4] = { 0, 0, 0, 0 }, l2[4] = { 0, 0, 0, 0 };
  for (; k + 4 <= n; k += 4)
    for (int l = 0; l < 4; ++l)
    {
      const float I = px[k + l];
      l0[l] += I * jac[k + l];
      l1[l] += I * ju[k + l];
      l2[l] += I * jv[k + l];
    }
#endif
  for (; k < n; ++k)
  {
    const float I = px[k];
    l0[0] += I * jac[k];
    l1[0] += I * ju[k];
    l2[0] += I * jv[k];
  }
  sum[0] = (l0[0] + l0[1]) + (l0[2] + l0[3]);
  sum[1] = (l1[0] + l1[1]) + (l1[2] + l1[3]);
  sum[2] = (l2[0] + l2[1]) + (l2[2] + l2[3]);
}

//! a += b.
void accumulate(JacobianMoments& a, const JacobianMoments& b)
{
  a.j += b.j;
  a.ju += b.ju;
  a.jv += b.jv;
  a.juu += b.juu;
  a.juv += b.juv;
  a.jvv += b.jvv;
}

//! m's coverage moments about m.ref from the band pixels' sums (m0 .. mvv, about ref already) and
//! the interior's (about the image origin): sum J (u - r)^2 = sum J u^2 - 2 r sum J u + r^2 sum J,
//! etc.
void momentsAboutRef(double m0, double mu, double mv, double muu, double muv, double mvv,
                     const JacobianMoments& inner, const Point2d& ref, RegionMoments& m)
{
  const double rx = ref.x, ry = ref.y;
  m.m0 = m0 + inner.j;
  m.mu = mu + inner.ju - rx * inner.j;
  m.mv = mv + inner.jv - ry * inner.j;
  m.muu = muu + inner.juu - 2.0 * rx * inner.ju + rx * rx * inner.j;
  m.muv = muv + inner.juv - rx * inner.jv - ry * inner.ju + rx * ry * inner.j;
  m.mvv = mvv + inner.jvv - 2.0 * ry * inner.jv + ry * ry * inner.j;
}

//! Smallest grey level whose cumulative count exceeds q * n.
int histogramQuantile(const std::array<uint32_t, 256>& h, uint32_t n, double q)
{
  const uint32_t target = static_cast<uint32_t>(q * n);
  uint32_t acc = 0;
  for (int i = 0; i < 256; ++i)
  {
    acc += h[i];
    if (acc > target)
      return i;
  }
  return 255;
}
}  // namespace

int chooseThreshold(const GrayView& img, const LampDetectorParams& params, uint32_t* histogram, double* background)
{
  if (!params.adaptive_threshold)
  {
    if (background)
      *background = 0.0;
    return std::clamp(params.threshold, 0, 255);
  }
  // Background brightness: median of a sparse grid of ~2000 samples; costs ~2 us.
  std::fill(histogram, histogram + 256, 0u);
  const int step = std::max(1, static_cast<int>(std::sqrt(double(img.width) * img.height / 2048.0)));
  // columns step / 2, step / 2 + step, ... < width of rows step / 2, ... < height
  const int first = step / 2;
  const int cols = first < img.width ? (img.width - 1 - first) / step + 1 : 0;
  const int rows = first < img.height ? (img.height - 1 - first) / step + 1 : 0;
  const uint32_t n = static_cast<uint32_t>(cols) * static_cast<uint32_t>(rows);
  for (int y = first; cols > 0 && y < img.height; y += step)
  {
    const uint8_t* p = img.row(y) + first;
    const uint8_t* const last = p + static_cast<size_t>(cols - 1) * static_cast<size_t>(step);
    for (;; p += step)
    {
      ++histogram[*p];
      if (p == last)
        break;
    }
  }
  uint32_t acc = 0;
  int median = 0;
  for (int i = 0; i < 256; ++i)
  {
    acc += histogram[i];
    if (2 * acc >= n)
    {
      median = i;
      break;
    }
  }
  if (background)
    *background = median;
  const int t = static_cast<int>(std::lround(median + params.adaptive_offset));
  return std::clamp(t, params.adaptive_min, params.adaptive_max);
}

//! Only the first this many components of a frame that may be a tube (kMinTubeArea) are tried
//! in pairs (two tubes of one lamp).
constexpr std::size_t kMaxPairedComponents = 64;
//! A component smaller than this fraction of the smallest expected lamp area (rectified px) is
//! no tube of a lamp (noise specks in a halo): it is not tried in pairs, nor counted in
//! kMaxPairedComponents.
constexpr double kMinTubeArea = 0.1;

//! The opening after the trim to the midpoint removes every part of the outline thinner than
//! 2r + 1 px: the tips of a thin tube, and of each tube of a two-tube lamp at its short sides.
//! Those tips are lamp, and the coverage band D1 \ E1 (one pixel beyond the outline) did not
//! reach them, so that the lamp lost them from its moments. Under vignetting and a halo they
//! are not alike at the two ends: the dim end (away from the image centre) has thinner tips
//! above the midpoint than the bright end, which its glow widens, so the lamp came out short at
//! its outer end and its centre moved toward the image centre (random_world seed 11, two tubes
//! 7 px wide: -0.97 px at 60-80 % of the image radius, 2 px short; +0.06 px without
//! vignetting). The band is widened to cover, beside the outline, the row spans of the
//! detection mask trimmed to the final midpoint that lie within this many px of the outline
//! (halo speckle farther out stays outside); their pixels weigh their coverage, as every band
//! pixel does. The levels are fitted again on rings outside the widened band: the background
//! ring of the outline lay on the tips.
constexpr int kBandReach = 8;
//! Steps of one px by which the widened outline then grows into the adjacent pixels above the
//! midpoint: the tips beyond the detection mask (below the global threshold at the dim end).
constexpr int kGrowSteps = 3;
//! kBandReach of a glaring lamp (trimGlare), without growth: its outline was trimmed, pass by
//! pass, off glow brighter than its first midpoint, which is to stay outside the band.
constexpr int kGlareBandReach = 2;
//! The levels are refitted outside the widened band only when it added at least this share of
//! the outline's row edges in pixels: a few tip pixels on a large lamp (352x288 and up: 1-5 % of
//! its row edges) hardly move the robust planes of its ring, while on a thin vignetted tube
//! (176x144) the tips are 20-100 % of them and the background ring lay on them.
constexpr double kRefitMinShare = 0.05;

class LampDetectorImpl
{
public:
  LampDetectorParams params;
  CameraModel camera;
  bool has_camera = false;
  //! When set, the lens is this grid error map and `camera` its ideal camera (no distortion).
  std::shared_ptr<const ErrorMap> error_map;
  //! Known lamp rectangles (the map may have several lamp sizes), most common first; empty = no
  //! recovery.
  std::vector<LampShape> shapes;
  //! Expected whole-lamp size (area bounds, shape tests); nullopt = the paper's pixel counts.
  std::optional<ExpectedLampSize> expected;
  LensTables tables;
  RunLabeler labeler;
  cv::Mat rect_map1, rect_map2;  //!< rectified pixel -> raw source (CV_16SC2 + CV_16UC1)
  DetectorStats stats;
  std::array<uint32_t, 256> histogram{};

  // per-component scratch, sized in setCamera()
  SpanRows hull, opened, refined, tmp, e1, e2, e3, e4, d1, d2, d3;
  std::vector<int> col_in_top, col_in_bot;  //!< per column, the interior's first / last row
  //! Covered length of the band outside the interior (the sum of its pixels' coverage, in the
  //! order rowEdgePoints() / columnEdgePoints() need it): per row left / right of the interior,
  //! per column above / below it; written by coverageMoments().
  std::vector<double> row_cover_left, row_cover_right, col_cover_top, col_cover_bot;
  std::vector<EdgePoint> edges;
  std::vector<EdgePoint> cut_points;  //!< outline pixels lying on the image border / valid edge
  //! A glaring lamp's outline pixels on the image border / valid edge before its glare trims,
  //! raw px (keepGlareCut).
  std::vector<EdgePoint> glare_cut;
  std::vector<RowPoint> chain;        //!< scratch of fillNotches(): one side's convex chain
  Ring ring_lamp, ring_background;  //!< the samples the lamp and background planes are fitted to

  void buildTables()
  {
    if (error_map)
      tables.build(*error_map, params.border_margin);
    else
      tables.build(camera, params.border_margin);
  }

  //! Rectified (P frame, or the error map's ideal frame) -> raw pixel.
  Point2d rectifiedToRaw(const Point2d& r) const
  {
    return error_map ? error_map->idealToRaw(r.x, r.y) : camera.rectifiedToRaw(r);
  }

  void build()
  {
    buildTables();
    labeler.reserve(camera.width, camera.height);
    const size_t h = static_cast<size_t>(camera.height), w = static_cast<size_t>(camera.width);
    for (auto* v : { &hull, &opened, &refined, &tmp, &e1, &e2, &e3, &e4, &d1, &d2, &d3 })
      v->assign(h);
    for (auto* v : { &col_in_top, &col_in_bot })
      v->assign(w, 0);
    for (auto* v : { &row_cover_left, &row_cover_right })
      v->assign(h, 0.0);
    for (auto* v : { &col_cover_top, &col_cover_bot })
      v->assign(w, 0.0);
    edges.clear();
    edges.reserve(4 * (w + h) + 16);
    cut_points.clear();
    cut_points.reserve(4 * (w + h) + 16);
    glare_cut.clear();
    glare_cut.reserve(4 * (w + h) + 16);
    chain.reserve(h);
    for (Ring* r : { &ring_lamp, &ring_background })
    {
      for (auto* a : { &r->X, &r->Y, &r->V })
        a->assign(w * h, 0);  // a ring lies within the frame
      r->n = 0;
    }
    used.assign(labeler.components().capacity(), 0);  // the most components a frame can have
    pair_candidates.reserve(kMaxPairedComponents);
    // Debug rectification maps from our own full plumb_bob model, or from E.
    cv::Mat mx(camera.height, camera.width, CV_32FC1), my(camera.height, camera.width, CV_32FC1);
    for (int v = 0; v < camera.height; ++v)
      for (int u = 0; u < camera.width; ++u)
      {
        const Point2d r = rectifiedToRaw({ double(u), double(v) });
        mx.at<float>(v, u) = static_cast<float>(r.x);
        my.at<float>(v, u) = static_cast<float>(r.y);
      }
    cv::convertMaps(mx, my, rect_map1, rect_map2, CV_16SC2);
  }

  double areaScale() const
  {
    const double s = camera.width / std::max(1.0, params.reference_width);
    return s * s;
  }

  //! True when the bounds come from the expected lamp size (else the paper's pixel counts).
  bool geometric() const { return params.area_from_geometry && expected && expected->max_area > 0.0; }

  //! Why `comp` is not measured: -1 too small, +1 too large, 0 in bounds. With the expected
  //! size, its area is compared in rectified px (raw area times the lens Jacobian at its centre:
  //! barrel distortion shrinks lamps toward the border in raw pixels, not in rectified ones).
  int areaVerdict(const RunComponent& comp) const;
  //! Squared relative size difference (length, width; within edge_slack px counts as equal) of
  //! `out` to the nearest known lamp shape; infinity without shapes.
  double knownSizeDistance2(const LampDetection& out) const;
  //! The known lamp shape nearest `out` in relative size (sides within `slack` px count as equal;
  //! the first of equals), its squared distance in `d2` (infinity without shapes); null without.
  const LampShape* nearestKnownShape(const LampDetection& out, double slack, double* d2) const;
  //! Shape tests of a measured lamp against the expected size (only with one): a whole lamp's
  //! aspect ratio and fill, a partial lamp's visible part no larger than the largest lamp.
  bool shapeFits(const LampDetection& out) const;

  bool shape_rejected = false;  //!< the last measure() returned false for the shape tests
  //! Run list measured together with the component's own (-1: none): the other tube of a
  //! two-tube lamp, see measureTubePairs().
  int32_t partner_first_run = -1;
  std::vector<uint8_t> used;  //!< per component: measured as one tube of a pair
  std::vector<std::size_t> pair_candidates;  //!< components tried in pairs (measureTubePairs)
  //! Area of `comp` in rectified px (raw area times the lens Jacobian at its box centre).
  double rectifiedArea(const RunComponent& comp) const;
  //! Measures pairs of too-small components that may be the two tubes of one lamp; marks the
  //! pairs that make a lamp in `used`.
  void measureTubePairs(const GrayView& img, std::vector<LampDetection>& lamps);
  //! A union `joint` of components `a` and `b` (null: too small to be a lamp alone) is one lamp:
  //! whole, within kPairedSizeTolerance of a known shape and closer to one than each part alone.
  bool pairedSizeFits(const GrayView& img, const LampDetection& joint, const RunComponent* a, const RunComponent* b);
  void addLamp(const LampDetection& det, std::vector<LampDetection>& lamps);
  //! Measures one component; false when nothing of it survives as a lamp.
  bool measure(const GrayView& img, const RunComponent& comp, LampDetection& out);

private:
  // The steps of measure(), in order. They pass their results through the scratch spans above
  // (hull, opened, refined, their rings), the covered lengths, `edges` and `cut_points`.
  void rowHull(const RunComponent& comp, const Window& win);
  //! @brief comp with the area of its row hull (with the partner's runs, the gap between two
  //! tubes included: the lamp's outline that measure() measures).
  RunComponent hullOf(const GrayView& img, const RunComponent& comp);
  //! True when the lamp level came from the mask's peak (lampLevelFromPeak: glare).
  bool fitLevelsNearMask(const GrayView& img, const Window& win, Levels& levels);
  bool lampLevelFromPeak(const GrayView& img, const SpanRows& mask, const Window& win, Levels& levels);
  void trimToMidpoint(const GrayView& img, const Window& win, const Levels& levels, const SpanRows& from);
  //! Fills the notches deeper than kNotchDepth of `spans`' outline (see fillNotches()), unless it
  //! reaches the image border or the lens model's edge (a partial lamp).
  void fillNotches(const Window& win, int width, int height, SpanRows& spans);
  //! Steps 3 again on a glaring lamp, from the refined outline, until it no longer shrinks.
  bool trimGlare(const GrayView& img, const Window& win, Levels& levels);
  //! True when the outline trimmed with the `first` levels lies on the lamp's glow, not at its
  //! edge: the lamp is clipped and the background ring of its outline (`levels`) is brighter than
  //! the first background by more than kGlowOnOutline of the contrast.
  bool glowOnOutline(const Levels& first, const Levels& levels) const;
  void fitLevelsNearOutline(const GrayView& img, const Window& win, Levels& levels);
  //! d1 = the coverage band widened to the lamp's pixels above the final midpoint that the
  //! opening took off the outline (see kBandReach); the levels refitted on rings outside it.
  void widenBand(const GrayView& img, const Window& win, Levels& levels, int reach, int grow_steps);
  //! glare_cut = the pixels of `refined` on the image border or the valid edge (raw px).
  void collectGlareCut(const Window& win);
  //! A glaring lamp cut by the border whose glare trims pulled its outline off the border:
  //! partial after all, its cut points glare_cut, without the outline points of the trimmed end.
  void keepGlareCut(const GrayView& img, const Window& win, const Levels& levels, RegionMoments& m);
  Point2d rectifiedCentre(const RunComponent& comp) const;
  void luminanceMoments(const GrayView& img, const Window& win, RegionMoments& m) const;
  void coverageMoments(const GrayView& img, const Window& win, const Levels& levels, RegionMoments& m);
  //! The first and last rows of each column's interior (col_in_top, col_in_bot).
  void columnExtents(const Window& win, int height);
  void collectEdgePoints(const Window& win, int width, int height);
  void rowEdgePoints(const Window& win, int width);
  void columnEdgePoints(const Window& win, int height);
  void describeByMoments(const RunComponent& comp, const RegionMoments& m, LampDetection& out) const;
  void scoreWholeLamp(LampDetection& out) const;
  //! Adds to a whole lamp's sigmas what its size's difference from the nearest known lamp shape
  //! leaves open: a length short by more than the width (an end that is not the lamp's: half of
  //! it along the axis), a width short by more than the length (one tube of two: half of it
  //! across), a width beyond the lamp's (across, and that width over the length on the axis);
  //! differences within edge_slack per side (soft edges, blur) add nothing.
  void addSizeMismatchSigmas(LampDetection& out) const;
  void scorePartialLamp(const RunComponent& comp, double visible_area, LampDetection& out) const;
  VisiblePart visiblePart(const LampDetection& out) const;
  double visibleAxis(const LampDetection& out) const;
  bool fitKnownShape(const VisiblePart& vp, const LampDetection& out, RectangleEstimate& fit,
                     const LampShape*& chosen) const;
  bool fitOneShape(const LampShape& sh, const VisiblePart& vp, const LampDetection& out,
                   RectangleEstimate& fit) const;
  bool unseenPartOutOfView(const RectangleEstimate& f, const VisiblePart& vp, const LampDetection& out) const;
  RectangleEstimate fitShapeAt(const RectangleEstimate& init, const VisiblePart& vp, const LampDetection& out) const;

  // Level planes from the rings in \ in_core (lamp) and out \ out_core (background).
  void fitLevels(const GrayView& img, const SpanRows& in, const SpanRows& in_core,
                 const SpanRows& out, const SpanRows& out_core, const Window& win, Levels& levels,
                 int passes, int stride);
  template <int Stride>
  void collectRing(const GrayView& img, const SpanRows& in, const SpanRows& in_core,
                   const SpanRows& out, const SpanRows& out_core, const Window& win);
  void startLevels(Levels& levels);
  void refitLevels(Levels& levels, int passes) const;

  bool nearEdge(int x, int y) const { return (tables.flags[tables.index(x, y)] & kLensNearEdge) != 0; }
  //! Adds the outline point at raw (x, y) of row y (kind 0, x fractional) or of column x (kind
  //! 1, y fractional), mapped to the rectified frame. The whole coordinate needs no
  //! interpolation: two table entries per coordinate instead of LensTables::rawToRectified()'s
  //! four, with the same result (its other weight is 0).
  void addEdge(double x, double y, uint8_t kind)
  {
    if (edges.size() >= edges.capacity())
      return;
    if (tables.width < 2 || tables.height < 2)
    {
      const Point2d r = tables.rawToRectified(x, y);
      edges.push_back(EdgePoint{ r.x, r.y, kind });
      return;
    }
    const bool along_row = kind == 0;
    const double t = along_row ? x : y;  // the fractional coordinate
    const int n = along_row ? tables.width : tables.height;
    int t0 = static_cast<int>(t);  // floor(t) without a libm call
    t0 = std::clamp(t0 > t ? t0 - 1 : t0, 0, n - 2);
    const double f = t - t0;
    const size_t i0 = along_row ? tables.index(t0, static_cast<int>(y)) : tables.index(static_cast<int>(x), t0);
    const size_t i1 = i0 + (along_row ? 1 : static_cast<size_t>(tables.width));
    edges.push_back(EdgePoint{ (1 - f) * tables.rect_u[i0] + f * tables.rect_u[i1],
                               (1 - f) * tables.rect_v[i0] + f * tables.rect_v[i1], kind });
  }
};

// --- one component --------------------------------------------------------------------------------

bool LampDetectorImpl::measure(const GrayView& img, const RunComponent& comp, LampDetection& out)
{
  shape_rejected = false;
  const Window win = componentWindow(comp, img.width, img.height);
  const int mr = std::max(0, params.morphology_radius);

  // 1. Row hull of the component, then the paper's erosion + dilation (an opening, which
  //    removes fringes thinner than 2r+1 px), on spans: O(rows).
  rowHull(comp, win);
  openSpans(hull, tmp, opened, mr, win.lo, win.hi, img.width);
  if (!anySpan(opened, win))
    return false;

  // 2. Local lamp level L and background level B as planes over the component (vignetting
  //    varies across a lamp), first from rings around the detection mask.
  Levels levels;
  const bool glare = fitLevelsNearMask(img, win, levels);
  const Levels first = levels;

  // 3. Refined outline: the global threshold only detects; with a bright halo its mask reaches
  //    several px beyond the tube (the halo at the edge is ~1/3 of the way from ceiling to tube).
  //    The edge is where the luminance crosses the local midpoint (L + B) / 2; each row's span
  //    is trimmed to the outermost pixels above it, then opened again against fringes. The
  //    levels are fitted again on rings of this outline.
  //    A glaring lamp (its level from the mask's peak), or a clipped one whose outline still
  //    lies on its glow (glowOnOutline), is trimmed again from each new outline and its levels,
  //    until the outline stops at the lamp's edge.
  trimToMidpoint(img, win, levels, opened);
  openSpans(tmp, e1, refined, mr, win.lo, win.hi, img.width);  // e1: scratch until its ring below
  if (!anySpan(refined, win))
    return false;
  fillNotches(win, img.width, img.height, refined);
  fitLevelsNearOutline(img, win, levels);
  const bool trim_glare = glare || glowOnOutline(first, levels);
  glare_cut.clear();
  if (trim_glare)
  {
    collectGlareCut(win);
    if (!trimGlare(img, win, levels))
      return false;
  }
  if (trim_glare)
    widenBand(img, win, levels, kGlareBandReach, 0);
  else
    widenBand(img, win, levels, kBandReach, kGrowSteps);

  // 4. Coverage and moments in the rectified frame, and the paper's eq. 6 (luminance-weighted
  //    CoG) over the detection mask.
  RegionMoments moments;
  moments.ref = rectifiedCentre(comp);
  luminanceMoments(img, win, moments);
  columnExtents(win, img.height);
  coverageMoments(img, win, levels, moments);
  if (!(moments.m0 > 0.0) || !(moments.y0 > 0.0))
    return false;

  // 5. Sub-pixel outline points for the rectangle fit.
  collectEdgePoints(win, img.width, img.height);
  if (!moments.partial && !glare_cut.empty())
    keepGlareCut(img, win, levels, moments);

  // 6. Results: the region moments, checked by a rectangle fit of the outline, or for a partial
  //    lamp the known rectangle fitted to its visible sides.
  describeByMoments(comp, moments, out);
  shape_rejected = geometric() && !shapeFits(out);
  if (shape_rejected)
    return false;
  if (moments.partial)
    scorePartialLamp(comp, moments.m0, out);
  else
    scoreWholeLamp(out);
  return true;
}

//! hull = per row of the window, the span from the component's leftmost to its rightmost pixel.
//! With a partner (the other tube of a two-tube lamp) both run lists make the hull, so that
//! the dim gap between the tubes lies inside it.
void LampDetectorImpl::rowHull(const RunComponent& comp, const Window& win)
{
  for (int y = win.lo; y <= win.hi; ++y)
    hull.set(y, Span());
  // Span() has its a far right and its b far left: the runs' min / max need no emptiness test
  for (const int32_t first : { comp.first_run, partner_first_run })
    for (int32_t r = first; r >= 0; r = labeler.runs()[r].next)
    {
      const PixelRun& run = labeler.runs()[r];
      int16_t& a = hull.a[run.y];
      int16_t& b = hull.b[run.y];
      a = static_cast<int16_t>(std::min<int>(a, run.x0));
      b = static_cast<int16_t>(std::max<int>(b, run.x1 - 1));
    }
}

//! L from a ring 2..3 px inside the opened mask, B from a ring 3 px outside; each fitted twice,
//! the second time without samples far from the first plane (louvre bars and the halo rim
//! inside the detection mask for L; tile seams and reflections for B). Only for the midpoint.
bool LampDetectorImpl::fitLevelsNearMask(const GrayView& img, const Window& win, Levels& levels)
{
  // Chessboard erosions and dilations compose (radius 2 then 2 is radius 4, clipping included).
  erodeSpans(opened, e2, 2, win.lo, win.hi);
  erodeSpans(e2, e4, 2, win.lo, win.hi);
  dilateSpans(opened, d2, 2, win.lo, win.hi, img.width);
  dilateSpans(d2, d3, 1, win.lo, win.hi, img.width);
  // A lamp at most 4 px across (thin lamps far away, small images) has no ring 2 px inside its
  // mask: its level comes from the mask itself (its high quantile, the lamp's own peak).
  const bool interior = anySpan(e2, win);
  if (interior)
    fitLevels(img, e2, e4, d3, d2, win, levels, 1, ringStride(win));
  else
    fitLevels(img, opened, e2, d3, d2, win, levels, 1, ringStride(win));
  return lampLevelFromPeak(img, interior ? e2 : opened, win, levels);
}

//! Grey level from which a mask's peak counts as clipped by the sensor (8-bit frames).
constexpr double kClippedLevel = 250.0;

//! A bright lamp's glare can lie above the detection threshold over many px around it (a lamp
//! clipped at 255 with a halo of 200 at its edge): the ring inside the mask is then on the
//! glare, not on the lamp, and the midpoint of its level and the background's lies below the
//! threshold, so that nothing is trimmed and the glare's outline is measured as the lamp's. When
//! the mask's own peak (the high quantile of the pixels in `mask`, the lamp's plateau) is clipped
//! and that ring's level is less than halfway from the background to the peak, or the mask's
//! median is clipped too and the ring is not, the ring lies on the glare and the peak is the lamp
//! level. The ring may be brighter than halfway: in a small image the ring 2 px inside the mask
//! of a lamp 17 px wide is on glare of 190 grey (background 82).
bool LampDetectorImpl::lampLevelFromPeak(const GrayView& img, const SpanRows& mask, const Window& win,
                                         Levels& levels)
{
  // A clipped ring above halfway for any peak (at most 255) passes the test below whatever the
  // histogram says: none needed.
  const double background = levels.background(0), ring = levels.lamp(0);
  if (ring >= kClippedLevel && ring >= background + 0.5 * (255.0 - background))
    return false;
  std::array<uint32_t, 256>& h = histogram;
  h.fill(0);
  uint32_t n = 0;
  for (int y = win.lo; y <= win.hi; ++y)
  {
    const Span& s = mask[y];
    const uint8_t* row = img.row(y);
    for (int x = s.a; !s.empty() && x <= s.b; ++x)
      ++h[row[x]];
    n += s.empty() ? 0 : static_cast<uint32_t>(s.b - s.a + 1);
  }
  if (n == 0)
    return false;
  const double peak = histogramQuantile(h, n, 0.9);
  // Only a lamp clipped by the sensor spreads glare over its outline that way; an unclipped one
  // keeps its ring's level (its plateau is what the ring sees). A ring above halfway is on glare
  // when most of the mask (its median) is clipped but the ring is not: the lamp's plateau then
  // fills the mask, and only glare is darker. A lamp clipped only in part (thin tubes with a gap,
  // a vignetted end) keeps its ring's level: its own plateau is below the peak there, and the
  // peak's midpoint would cut its dim end off.
  const bool plateau_clipped = histogramQuantile(h, n, 0.5) >= kClippedLevel;
  const bool above_halfway = ring >= background + 0.5 * (peak - background);
  if (peak < kClippedLevel || (above_halfway && (!plateau_clipped || ring >= kClippedLevel)))
    return false;
  levels.lamp = Eigen::Vector3d(peak, 0.0, 0.0);
  return true;
}

//! A clipped lamp's glow (the halo around it) scales with its true radiance, which the sensor
//! cuts at 255: next to the edge it can lie above the midpoint of the clipped level and the
//! ceiling (random_world seed 29: glow of 200 grey beside a lamp at 255 on a ceiling of 74), and
//! the first trim keeps 2 px of it on every side (lamps 30 % too wide, their centres pulled toward
//! the brighter glow, i.e. toward the image centre under vignetting). The background ring 2 px
//! outside that outline then lies on the glow, far above the first background; at a lamp's own
//! edge it lies on the ceiling (a sharp or blurred edge), or low on a soft edge's ramp.
constexpr double kGlowOnOutline = 0.15;

bool LampDetectorImpl::glowOnOutline(const Levels& first, const Levels& levels) const
{
  const double b0 = first.background(0), l = levels.lamp(0);
  return l >= kClippedLevel && levels.background(0) - b0 > kGlowOnOutline * (l - b0);
}

void LampDetectorImpl::collectGlareCut(const Window& win)
{
  for (int y = win.lo; y <= win.hi; ++y)
  {
    const Span& s = refined[y];
    for (int x = s.a; !s.empty() && x <= s.b && glare_cut.size() < glare_cut.capacity(); ++x)
    {
      const size_t i = tables.index(x, y);
      if (!(tables.flags[i] & kLensValid) || (tables.flags[i] & kLensNearEdge))
        glare_cut.push_back(EdgePoint{ static_cast<double>(x), static_cast<double>(y), 0 });
    }
  }
}

//! (px) outline points this much farther from the cut than the nearest of them are kept: the
//! trimmed end is a line at about one distance from the cut, the lamp's sides run away from it.
constexpr double kGlareCutBand = 3.0;
//! (fraction of the contrast L - B) the least mean coverage of the trimmed-off pixels on the
//! border for them to be the lamp's: glow falls off away from the lamp, so on the border it
//! lies at or below the glow ring beside the outline (B, coverage <= 0); a vignetted lamp's
//! plateau lies well above it (test_vision_recall, seed 45's lamps: 0.40 and 0.49).
constexpr double kGlareCutCoverage = 0.25;

//! Under a lens's vignetting the lamp's plateau at the border can lie below the midpoint of
//! its clipped peak and its glow: the glare trims then cut the lamp's dim end off at the border
//! (random_world seed 45's lamps: 17 px), and the lamp, cut by the border, looks whole with its
//! centre half that off. When the pixels trimmed off the border are the lamp's (brighter than
//! its glow ring, kGlareCutCoverage), its outline there is no edge: the lamp is partial, and the
//! outline points within kGlareCutBand of the nearest one to the cut are dropped (the trimmed
//! end and the first px of the sides beside it).
void LampDetectorImpl::keepGlareCut(const GrayView& img, const Window& win, const Levels& levels, RegionMoments& m)
{
  const Eigen::Vector3d& pl = levels.lamp;
  const Eigen::Vector3d& pb = levels.background;
  double coverage_sum = 0.0;
  for (const EdgePoint& p : glare_cut)
  {
    const double xx = p.u - win.xc, yy = p.v - win.yc;
    const double l = pl(0) + pl(1) * xx + pl(2) * yy, b = pb(0) + pb(1) * xx + pb(2) * yy;
    const int x = static_cast<int>(p.u), y = static_cast<int>(p.v);
    coverage_sum += (img.row(y)[x] - b) / std::max(8.0, l - b);
  }
  if (coverage_sum < kGlareCutCoverage * glare_cut.size())
    return;  // glow between the lamp's end and the border
  m.partial = true;
  cut_points.clear();
  for (const EdgePoint& p : glare_cut)
  {
    const size_t i = tables.index(static_cast<int>(p.u), static_cast<int>(p.v));
    cut_points.push_back(EdgePoint{ tables.rect_u[i], tables.rect_v[i], 0 });
  }
  const auto distanceToCut = [&](const EdgePoint& p) {
    double d2 = std::numeric_limits<double>::infinity();
    for (const EdgePoint& c : cut_points)
      d2 = std::min(d2, (p.u - c.u) * (p.u - c.u) + (p.v - c.v) * (p.v - c.v));
    return std::sqrt(d2);
  };
  double nearest = std::numeric_limits<double>::infinity();
  for (const EdgePoint& p : edges)
    nearest = std::min(nearest, distanceToCut(p));
  const double keep = nearest + kGlareCutBand;
  edges.erase(std::remove_if(edges.begin(), edges.end(), [&](const EdgePoint& p) { return distanceToCut(p) < keep; }),
              edges.end());
}

//! Most trims of a glaring lamp's outline (each moves it inward by the glare above the midpoint).
constexpr int kMaxGlareTrims = 8;

bool LampDetectorImpl::trimGlare(const GrayView& img, const Window& win, Levels& levels)
{
  const int mr = std::max(0, params.morphology_radius);
  auto pixels = [&](const SpanRows& spans) {
    long n = 0;
    for (int y = win.lo; y <= win.hi; ++y)
      n += spans[y].empty() ? 0 : spans[y].b - spans[y].a + 1;
    return n;
  };
  long before = pixels(refined);
  for (int k = 0; k < kMaxGlareTrims; ++k)
  {
    lampLevelFromPeak(img, refined, win, levels);
    trimToMidpoint(img, win, levels, refined);
    openSpans(tmp, e1, refined, mr, win.lo, win.hi, img.width);
    if (!anySpan(refined, win))
      return false;
    fillNotches(win, img.width, img.height, refined);
    fitLevelsNearOutline(img, win, levels);
    const long after = pixels(refined);
    if (after >= before)
      break;
    before = after;
  }
  return true;
}

//! tmp = each row of `from` trimmed to its outermost pixels brighter than (L + B) / 2.
void LampDetectorImpl::trimToMidpoint(const GrayView& img, const Window& win, const Levels& levels,
                                      const SpanRows& from)
{
  // The midpoint of the two planes is linear along a row: mid(x) = m0 + mx x, from the row's
  // offset once per row.
  const Eigen::Vector3d m = 0.5 * (levels.lamp + levels.background);
  const double mx = m(1);
  for (int y = win.lo; y <= win.hi; ++y)
  {
    Span r;
    const Span& s0 = from[y];
    if (!s0.empty())
    {
      const uint8_t* row = img.row(y);
      const double m0 = m(0) + m(2) * (y - win.yc) - mx * win.xc;
      int a = s0.a, b = s0.b;
      while (a <= b && row[a] <= m0 + mx * a)
        ++a;
      while (b >= a && row[b] <= m0 + mx * b)
        --b;
      if (a <= b)
        r = Span{ a, b };
    }
    tmp.set(y, r);
  }
}

//! Deepest notch (px, along a row) of a trimmed outline that fillNotches() leaves: a lamp's
//! digitised edge departs from its convex hull by less.
constexpr int kNotchDepth = 2;

namespace
{
//! (b - o) x (c - o) in the (y, x) plane: > 0 when o, b, c turn toward +x.
long turn(const RowPoint& o, const RowPoint& b, const RowPoint& c)
{
  return static_cast<long>(b.y - o.y) * (c.x - o.x) - static_cast<long>(b.x - o.x) * (c.y - o.y);
}

//! chain = the convex chain of the rows' left ends (left: the lower hull in x) or right ends
//! (the upper hull), rows lo .. hi in order (Andrew's monotone chain).
void sideChain(const SpanRows& spans, int lo, int hi, bool left, std::vector<RowPoint>& chain)
{
  chain.clear();
  for (int y = lo; y <= hi; ++y)
  {
    const Span s = spans[y];
    if (s.empty())
      continue;
    const RowPoint p{ y, left ? s.a : s.b };
    while (chain.size() >= 2 && (left ? turn(chain[chain.size() - 2], chain.back(), p) <= 0
                                      : turn(chain[chain.size() - 2], chain.back(), p) >= 0))
      chain.pop_back();
    chain.push_back(p);
  }
}

//! The chain's x at row y (between its first and last row), linear between its vertices;
//! `k` is the vertex the search starts from (rows are visited in order).
double chainAt(const std::vector<RowPoint>& chain, int y, std::size_t& k)
{
  while (k + 1 < chain.size() && chain[k + 1].y <= y)
    ++k;
  if (k + 1 >= chain.size())
    return chain[k].x;
  const RowPoint &p = chain[k], &q = chain[k + 1];
  return p.x + static_cast<double>(q.x - p.x) * (y - p.y) / (q.y - p.y);
}
}  // namespace

//! A lamp is a convex rectangle (its raw image under barrel distortion too), but the trim to the
//! midpoint keeps each row's outermost bright pixels only: where a dim part of the lamp reaches
//! its outline (the louvre gap between two tubes meeting a short side) the trimmed outline has a
//! notch, asymmetric about the lamp's axis unless the lamp lies along a pixel axis, which turns
//! the moments' axis (1.1 deg on a two-tube lamp 17 deg off the rows, random_world seed 30) and
//! shortens / widens its rectangle. Each row end lying more than kNotchDepth px inside the
//! convex hull of the outline moves out to the hull (rows without a span between two with one
//! are filled too); shallower departures (the digitised edge) stay.
void LampDetectorImpl::fillNotches(const Window& win, int width, int height, SpanRows& spans)
{
  int lo = win.lo, hi = win.hi;
  while (lo <= hi && spans[lo].empty())
    ++lo;
  while (hi >= lo && spans[hi].empty())
    --hi;
  if (hi - lo < 2)
    return;
  // A lamp cut by the image border or the lens model's edge is partial: its visible part is left
  // as measured (recovery fits the known rectangle to its sides).
  if (lo == 0 || hi == height - 1)
    return;
  for (int y = lo; y <= hi; ++y)
  {
    const Span s = spans[y];
    if (!s.empty() && (s.a <= 0 || s.b >= width - 1 || nearEdge(s.a, y) || nearEdge(s.b, y)))
      return;
  }
  for (const bool left : { true, false })
  {
    sideChain(spans, lo, hi, left, chain);
    std::size_t k = 0;
    for (int y = lo; y <= hi; ++y)
    {
      const double h = chainAt(chain, y, k);
      Span s = spans[y];
      if (left)
      {
        const int a = static_cast<int>(std::ceil(h - 1e-9));
        if (s.empty() || s.a - a > kNotchDepth)
          s.a = a;
      }
      else
      {
        const int b = static_cast<int>(std::floor(h + 1e-9));
        if (s.empty() || b - s.b > kNotchDepth)
          s.b = b;
        if (s.empty())
          s = Span{};  // the span passes expect an empty row as (kNoSpanA, kNoSpanB)
      }
      spans.set(y, s);
    }
  }
}

//! Rings of the refined outline: interior E1, band D1 \ E1 (every pixel a sharp edge crosses is
//! within one pixel of the midpoint outline), lamp ring E1 \ E3, background ring D2 \ D1 (as
//! close to the edge as possible: the halo falls off outward). The levels are refitted three
//! times, each time without samples far from the previous planes.
void LampDetectorImpl::fitLevelsNearOutline(const GrayView& img, const Window& win, Levels& levels)
{
  erodeSpans(refined, e1, 1, win.lo, win.hi);
  erodeSpans(e1, e3, 2, win.lo, win.hi);
  dilateSpans(refined, d1, 1, win.lo, win.hi, img.width);
  dilateSpans(d1, d2, 1, win.lo, win.hi, img.width);
  fitLevels(img, e1, e3, d2, d1, win, levels, 3, ringStride(win));
}

namespace
{
//! dst = per row the hull of the spans of a and b (dst may be a); whether it differs from a.
bool uniteSpans(const SpanRows& a, const SpanRows& b, SpanRows& dst, const Window& win)
{
  bool differs = false;
  for (int y = win.lo; y <= win.hi; ++y)
  {
    const Span r = a[y], t = b[y];
    const Span u{ std::min(r.a, t.a), std::max(r.b, t.b) };  // Span() is neutral for both
    differs = differs || u.a != r.a || u.b != r.b;
    dst.set(y, u);
  }
  return differs;
}

//! The pixels of `wide` beyond `narrow` (per row, wide's span contains narrow's) over the left
//! and right edges of narrow's rows (two per non-empty row); 0 when nothing was added.
double addedShare(const SpanRows& narrow, const SpanRows& wide, const Window& win)
{
  long added = 0, edges = 0;
  for (int y = win.lo; y <= win.hi; ++y)
  {
    const Span r = narrow[y], w = wide[y];
    const long inner = r.empty() ? 0 : r.b - r.a + 1;
    added += w.empty() ? 0 : (w.b - w.a + 1) - inner;
    edges += r.empty() ? 0 : 2;
  }
  return added == 0 ? 0.0 : static_cast<double>(added) / static_cast<double>(std::max(1L, edges));
}
}  // namespace

void LampDetectorImpl::widenBand(const GrayView& img, const Window& win, Levels& levels, int reach, int grow_steps)
{
  trimToMidpoint(img, win, levels, hull);  // tmp: the detection mask trimmed to the final levels
  dilateSpans(refined, e2, reach, win.lo, win.hi, img.width);
  intersectSpans(e2, tmp, win.lo, win.hi);
  uniteSpans(refined, tmp, e4, win);
  for (int k = 0; k < grow_steps; ++k)
  {
    dilateSpans(e4, e2, 1, win.lo, win.hi, img.width);
    trimToMidpoint(img, win, levels, e2);  // tmp: one px around e4, trimmed to the midpoint
    if (!uniteSpans(e4, tmp, e4, win))
      break;
  }
  const double share = addedShare(refined, e4, win);
  if (share == 0.0)
    return;  // d1 and the levels stay those of the outline
  dilateSpans(e4, d1, 1, win.lo, win.hi, img.width);
  if (share < kRefitMinShare)
    return;  // a few tip pixels: the ring's robust planes stay as they are
  // The background ring D2 \ D1 of the outline lay on the tips: fitted again outside them.
  dilateSpans(d1, d2, 1, win.lo, win.hi, img.width);
  fitLevels(img, e1, e3, d2, d1, win, levels, 3, ringStride(win));
}

// --- level planes ---------------------------------------------------------------------------------

//! Lamp plane from the ring in \ in_core, background plane from the ring out \ out_core.
void LampDetectorImpl::fitLevels(const GrayView& img, const SpanRows& in, const SpanRows& in_core,
                                 const SpanRows& out, const SpanRows& out_core, const Window& win,
                                 Levels& levels, int passes, int stride)
{
  if (stride == 4)
    collectRing<4>(img, in, in_core, out, out_core, win);
  else if (stride == 2)
    collectRing<2>(img, in, in_core, out, out_core, win);
  else
    collectRing<1>(img, in, in_core, out, out_core, win);
  startLevels(levels);
  refitLevels(levels, passes);
}

//! ring = the pixels of in \ in_core (lamp ring) and of out \ out_core (background ring) whose
//! (x + y) is a multiple of `stride`, and the histogram of each ring.
template <int Stride>
void LampDetectorImpl::collectRing(const GrayView& img, const SpanRows& in, const SpanRows& in_core,
                                   const SpanRows& out, const SpanRows& out_core, const Window& win)
{
  const int cx2 = win.wx0 + win.wx1, cy2 = win.lo + win.hi;  // the doubled window centre
  constexpr int odd = Stride - 1;  // Stride is 1, 2 or 4: a mask, no division (this runs for every row)
  auto fill = [&](Ring& ring, const SpanRows& span, const SpanRows& core) {
    ring.bound = std::max({ 256, win.ww, win.hi - win.lo + 1 });
    ring.hist.fill(0);
    int16_t *X = ring.X.data(), *Y = ring.Y.data(), *V = ring.V.data();
    uint32_t* hist = ring.hist.data();
    std::size_t n = 0;  // the buffers hold a whole frame: no ring overflows them
    // pixels a .. b of row y with (x + y) % Stride == 0 (staggered from row to row)
    auto segment = [&](const uint8_t* row, int y, int a, int b) {
      const int16_t Yr = static_cast<int16_t>(2 * y - cy2);
      for (int x = a + ((-(a + y)) & odd); x <= b; x += Stride, ++n)  // a, y >= 0
      {
        X[n] = static_cast<int16_t>(2 * x - cx2);
        Y[n] = Yr;
        V[n] = row[x];
        ++hist[row[x]];
      }
    };
    for (int y = win.lo; y <= win.hi; ++y)
    {
      const Span s = span[y], c = core[y];
      if (s.empty())
        continue;
      const uint8_t* row = img.row(y);
      if (c.empty())
        segment(row, y, s.a, s.b);
      else
      {
        segment(row, y, s.a, std::min(s.b, c.a - 1));
        segment(row, y, std::max(s.a, c.b + 1), s.b);
      }
    }
    ring.n = n;
  };
  fill(ring_lamp, in, in_core);
  fill(ring_background, out, out_core);
}

//! Each plane's start: a constant, from the histogram of its ring.
void LampDetectorImpl::startLevels(Levels& levels)
{
  // Robust start: the lamp level is a high quantile of the inner ring (louvre bars and a halo
  // rim inside the detection mask are darker), the background the median of the outer ring.
  const uint32_t nin = static_cast<uint32_t>(ring_lamp.n), nout = static_cast<uint32_t>(ring_background.n);
  if (nin > 0)
    levels.lamp = Eigen::Vector3d(histogramQuantile(ring_lamp.hist, nin, 0.9), 0.0, 0.0);
  if (nout > 0)
    levels.background = Eigen::Vector3d(histogramQuantile(ring_background.hist, nout, 0.5), 0.0, 0.0);
}

//! The plane fitted to the samples of `ring` that lie within `tol` of plane p. Each sample
//! weighs 0 or 1 (no branch: mispredicted inlier tests would stall the loop), from its residual
//! in float (the same float operations in the SSE2 lanes and in the scalar code, so both keep
//! the same samples); the sums of n, X, Y, X^2 ... are sums of integers, exact in 32-bit lanes
//! (emptied into 64-bit totals before they can overflow) and in doubles, so both paths give the
//! same planes.
namespace
{
//! The float residual test of one sample (the scalar twin of the SSE2 lanes).
inline bool keepSample(float x, float y, float v, float p0, float p1, float p2, float tol)
{
  const float px = p1 * x;
  const float py = p2 * y;
  const float r = v - ((p0 + px) + py);
  return std::fabs(r) <= tol;
}

//! s[0..8] += the sums (n, X, Y, XX, XY, YY, V, XV, YV) over samples i0 .. i1-1 of `ring`.
void planeSumsScalar(const Ring& ring, std::size_t i0, std::size_t i1, const float q[4], int64_t s[9])
{
  for (std::size_t i = i0; i < i1; ++i)
  {
    const int64_t x = ring.X[i], y = ring.Y[i], v = ring.V[i];
    if (!keepSample(static_cast<float>(x), static_cast<float>(y), static_cast<float>(v), q[0], q[1], q[2], q[3]))
      continue;
    s[0] += 1;
    s[1] += x;
    s[2] += y;
    s[3] += x * x;
    s[4] += x * y;
    s[5] += y * y;
    s[6] += v;
    s[7] += x * v;
    s[8] += y * v;
  }
}

#if CLN_VISION_SSE2
//! The 0 / -1 inlier masks (32-bit lanes) of four samples, as keepSample() decides them.
inline __m128i keepLanes(__m128i xs, __m128i ys, __m128i vs, const float q[4])
{
  const __m128 fx = _mm_cvtepi32_ps(xs), fy = _mm_cvtepi32_ps(ys), fv = _mm_cvtepi32_ps(vs);
  const __m128 px = _mm_mul_ps(_mm_set1_ps(q[1]), fx), py = _mm_mul_ps(_mm_set1_ps(q[2]), fy);
  const __m128 r = _mm_sub_ps(fv, _mm_add_ps(_mm_add_ps(_mm_set1_ps(q[0]), px), py));
  return _mm_castps_si128(_mm_cmple_ps(_mm_andnot_ps(_mm_set1_ps(-0.0f), r), _mm_set1_ps(q[3])));
}

//! planeSumsScalar over i0 .. i0 + 8k, eight samples at a time; returns where it stopped.
//! _mm_madd_epi16 gives each 32-bit lane the sum of two products of 16-bit samples, exactly.
std::size_t planeSumsSse2(const Ring& ring, std::size_t i0, std::size_t n, const float q[4], int64_t s[9])
{
  const __m128i zero = _mm_setzero_si128(), one = _mm_set1_epi16(1);
  // each lane gains at most 2 bound^2 per step: empty the 32-bit lanes before they can overflow
  const int64_t b = ring.bound;
  const std::size_t chunk = static_cast<std::size_t>(std::max<int64_t>(1, 2147483647 / (2 * b * b))) * 8;
  auto load = [](const int16_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); };
  std::size_t i = i0;
  while (i + 8 <= n)
  {
    // named accumulators (registers, not a stack array)
    __m128i an = zero, ax = zero, ay = zero, axx = zero, axy = zero, ayy = zero, av = zero, axv = zero, ayv = zero;
    const std::size_t end = std::min(n, i + chunk);
    for (; i + 8 <= end; i += 8)
    {
      const __m128i x = load(ring.X.data() + i), y = load(ring.Y.data() + i), v = load(ring.V.data() + i);
      // sign-extended halves for the float residuals (V >= 0)
      const __m128i lo = keepLanes(_mm_srai_epi32(_mm_unpacklo_epi16(x, x), 16),
                                   _mm_srai_epi32(_mm_unpacklo_epi16(y, y), 16), _mm_unpacklo_epi16(v, zero), q);
      const __m128i hi = keepLanes(_mm_srai_epi32(_mm_unpackhi_epi16(x, x), 16),
                                   _mm_srai_epi32(_mm_unpackhi_epi16(y, y), 16), _mm_unpackhi_epi16(v, zero), q);
      const __m128i keep = _mm_packs_epi32(lo, hi);  // eight 16-bit 0 / -1
      const __m128i kx = _mm_and_si128(keep, x), ky = _mm_and_si128(keep, y), kv = _mm_and_si128(keep, v);
      an = _mm_sub_epi32(an, _mm_madd_epi16(keep, one));
      ax = _mm_add_epi32(ax, _mm_madd_epi16(kx, one));
      ay = _mm_add_epi32(ay, _mm_madd_epi16(ky, one));
      axx = _mm_add_epi32(axx, _mm_madd_epi16(kx, x));
      axy = _mm_add_epi32(axy, _mm_madd_epi16(kx, y));
      ayy = _mm_add_epi32(ayy, _mm_madd_epi16(ky, y));
      av = _mm_add_epi32(av, _mm_madd_epi16(kv, one));
      axv = _mm_add_epi32(axv, _mm_madd_epi16(kx, v));
      ayv = _mm_add_epi32(ayv, _mm_madd_epi16(ky, v));
    }
    const __m128i acc[9] = { an, ax, ay, axx, axy, ayy, av, axv, ayv };
    for (int k = 0; k < 9; ++k)
    {
      int32_t lanes[4];
      _mm_storeu_si128(reinterpret_cast<__m128i*>(lanes), acc[k]);
      s[k] += int64_t{ lanes[0] } + lanes[1] + lanes[2] + lanes[3];
    }
  }
  return i;
}
#endif

PlaneFit fitPlane(const Ring& ring, const Eigen::Vector3d& p, double tol)
{
  // p1 * X == p(1) * (0.5 X): the plane over doubled coordinates
  const float q[4] = { static_cast<float>(p(0)), static_cast<float>(0.5 * p(1)), static_cast<float>(0.5 * p(2)),
                       static_cast<float>(tol) };
  int64_t s[9] = { 0, 0, 0, 0, 0, 0, 0, 0, 0 };  // n, X, Y, XX, XY, YY, V, XV, YV
  std::size_t i = 0;
#if CLN_VISION_SSE2
  i = planeSumsSse2(ring, 0, ring.n, q, s);
#endif
  planeSumsScalar(ring, i, ring.n, q, s);
  double d[9];
  for (int k = 0; k < 9; ++k)
    d[k] = static_cast<double>(s[k]);
  return PlaneFit(d);
}
}  // namespace

//! `passes` least-squares refits of both planes over their rings, each without the samples
//! farther than 15 % of the contrast from the previous plane.
void LampDetectorImpl::refitLevels(Levels& levels, int passes) const
{
  Eigen::Vector3d& plane_l = levels.lamp;
  Eigen::Vector3d& plane_b = levels.background;
  for (int pass = 0; pass < passes; ++pass)
  {
    const double contrast = std::max(10.0, plane_l(0) - plane_b(0));
    const double tol = 0.15 * contrast;
    const PlaneFit fl = fitPlane(ring_lamp, plane_l, tol);
    const PlaneFit fb = fitPlane(ring_background, plane_b, tol);
    if (fl.n > 0)
      plane_l = fl.solve();
    if (fb.n > 0)
      plane_b = fb.solve();
  }
}

// --- moments --------------------------------------------------------------------------------------

//! Rectified position of the component's bounding-box centre pixel.
Point2d LampDetectorImpl::rectifiedCentre(const RunComponent& comp) const
{
  return { tables.rect_u[tables.index((comp.x_min + comp.x_max) / 2, (comp.y_min + comp.y_max) / 2)],
           tables.rect_v[tables.index((comp.x_min + comp.x_max) / 2, (comp.y_min + comp.y_max) / 2)] };
}

//! Paper eq. 6: luminance-weighted sums over the opened detection mask, each pixel at its
//! rectified position with its rectified area.
void LampDetectorImpl::luminanceMoments(const GrayView& img, const Window& win, RegionMoments& m) const
{
  const Point2d ref = m.ref;
  double y0 = 0, yu = 0, yv = 0;
  for (int y = win.lo; y <= win.hi; ++y)
  {
    const Span& s0 = opened[y];
    if (s0.empty())
      continue;
    const size_t i0 = tables.index(s0.a, y);
    float sum[3];
    luminanceRowSums(img.row(y) + s0.a, tables.jacobian.data() + i0, tables.jac_rect_u.data() + i0,
                     tables.jac_rect_v.data() + i0, s0.b - s0.a + 1, sum);
    y0 += sum[0];
    yu += sum[1];
    yv += sum[2];
  }
  // about the reference: sum I J (u - r) = sum I J u - r sum I J
  m.y0 = y0;
  m.yu = yu - ref.x * y0;
  m.yv = yv - ref.y * y0;
}

//! Coverage of every band pixel and the coverage moments. Interior pixels weigh 1 (louvre bars
//! and vignetting inside the lamp do not matter), band pixels their covered fraction
//! (I - B) / (L - B); each pixel contributes its rectified area (Jacobian) at its rectified
//! position. Outline pixels on the image border or the valid edge make the lamp partial and
//! are kept as cut points. Each band pixel's coverage (as float) is also added to the covered
//! lengths of its row and column (row_cover_left .. col_cover_bot, needs columnExtents()), in
//! the order of x within a row and of y within a column.
void LampDetectorImpl::coverageMoments(const GrayView& img, const Window& win, const Levels& levels,
                                       RegionMoments& m)
{
  const Eigen::Vector3d& plane_l = levels.lamp;
  const Eigen::Vector3d& plane_b = levels.background;
  const double xc = win.xc, yc = win.yc;
  const Point2d ref = m.ref;
  double m0 = 0, mu = 0, mv = 0, muu = 0, muv = 0, mvv = 0;
  JacobianMoments inner;  // the interior (coverage 1), about the image origin
  bool partial = false;
  cut_points.clear();
  for (int y = win.lo; y <= win.hi; ++y)
  {
    const Span band = d1[y];
    double left = 0.0, right = 0.0;
    if (band.empty())
    {
      row_cover_left[y] = row_cover_right[y] = 0.0;
      continue;
    }
    const uint8_t* row = img.row(y);
    const Span in = e1[y];
    const Span s = refined[y];
    const double yy = y - yc;
    const double lb = plane_l(0) + plane_l(2) * yy, bb = plane_b(0) + plane_b(2) * yy;
    auto edgePixel = [&](int x, double& side) {
      const size_t i = tables.index(x, y);
      const double xx = x - xc;
      const double l = lb + plane_l(1) * xx, b = bb + plane_b(1) * xx;
      const double c = std::clamp((row[x] - b) / std::max(8.0, l - b), 0.0, 1.0);
      if (s.contains(x))
      {
        const uint8_t f = tables.flags[i];
        if (!(f & kLensValid) || (f & kLensNearEdge))
        {
          partial = true;
          if (cut_points.size() < cut_points.capacity())
            cut_points.push_back(EdgePoint{ tables.rect_u[i], tables.rect_v[i], 0 });
        }
      }
      // covered lengths: a band pixel outside the interior lies above or below its column's one
      const float cf = static_cast<float>(c);
      side += cf;
      if (y < col_in_top[x])
        col_cover_top[x] += cf;
      else if (y > col_in_bot[x])
        col_cover_bot[x] += cf;
      const double du = tables.rect_u[i] - ref.x, dv = tables.rect_v[i] - ref.y;
      const double w = c * tables.jacobian[i];
      m0 += w;
      mu += w * du;
      mv += w * dv;
      muu += w * du * du;
      muv += w * du * dv;
      mvv += w * dv * dv;
    };
    // The interior lies inside the band (an erosion inside a dilation of the same outline).
    int ia = std::max(band.a, in.a), ib = std::min(band.b, in.b);
    if (in.empty() || ia > ib)
    {
      ia = band.b + 1;
      ib = band.b;
    }
    // an interior wholly left of the band has the band on its right
    double& first = !in.empty() && in.b < band.a ? right : left;
    for (int x = band.a; x < ia; ++x)
      edgePixel(x, first);
    if (ia <= ib)
      accumulate(inner, tables.spanMoments(y, ia, ib));
    for (int x = ib + 1; x <= band.b; ++x)
      edgePixel(x, right);
    row_cover_left[y] = left;
    row_cover_right[y] = right;
  }
  m.partial = partial;
  momentsAboutRef(m0, mu, mv, muu, muv, mvv, inner, ref, m);
}

// --- outline points -------------------------------------------------------------------------------

//! The first and last rows of each column's interior (e1), for the covered lengths and
//! columnEdgePoints(); the columns' covered lengths cleared. (The band's own first and last rows
//! are not needed: its pixels are summed where they are, in coverageMoments().)
void LampDetectorImpl::columnExtents(const Window& win, int height)
{
  for (int x = win.wx0; x <= win.wx1; ++x)
  {
    col_in_top[x] = height;
    col_in_bot[x] = -1;
    col_cover_top[x] = col_cover_bot[x] = 0.0;
  }
  firstRowCovering<1>(e1, win.lo, win.hi, col_in_top);
  firstRowCovering<-1>(e1, win.hi, win.lo, col_in_bot);
}

//! edges = sub-pixel outline points: along each row the covered length left / right of the
//! interior gives the crossing; along each column the same for the top / bottom sides. Points
//! next to the image border or the valid edge are cuts, not sides, and are left out. Needs
//! columnExtents() and coverageMoments() of the same outline.
void LampDetectorImpl::collectEdgePoints(const Window& win, int width, int height)
{
  edges.clear();
  rowEdgePoints(win, width);
  columnEdgePoints(win, height);
}

//! Left and right crossings of every row.
void LampDetectorImpl::rowEdgePoints(const Window& win, int width)
{
  for (int y = win.lo; y <= win.hi; ++y)
  {
    const Span in = e1[y];
    const Span s = refined[y];
    if (in.empty() || s.empty())
      continue;
    if (!nearEdge(s.a, y) && s.a > 0)
      addEdge(in.a - 0.5 - row_cover_left[y], y, 0);
    if (!nearEdge(s.b, y) && s.b < width - 1)
      addEdge(in.b + 0.5 + row_cover_right[y], y, 0);
  }
}

//! Top and bottom crossings of every column with an interior.
void LampDetectorImpl::columnEdgePoints(const Window& win, int height)
{
  for (int x = win.wx0; x <= win.wx1; ++x)
  {
    if (col_in_bot[x] < 0)
      continue;
    const int top = col_in_top[x], bot = col_in_bot[x];
    // outermost mask pixel of this column, to recognise cuts
    int s_top = top, s_bot = bot;
    while (s_top - 1 >= win.lo && refined[s_top - 1].contains(x))
      --s_top;
    while (s_bot + 1 <= win.hi && refined[s_bot + 1].contains(x))
      ++s_bot;
    if (!nearEdge(x, s_top) && s_top > 0)
      addEdge(x, top - 0.5 - col_cover_top[x], 1);
    if (!nearEdge(x, s_bot) && s_bot < height - 1)
      addEdge(x, bot + 0.5 + col_cover_bot[x], 1);
  }
}

// --- results --------------------------------------------------------------------------------------

//! out = the component's box and the lamp as its coverage moments give it (centroid, axis, and
//! the sides of the rectangle with the same second moments).
void LampDetectorImpl::describeByMoments(const RunComponent& comp, const RegionMoments& m, LampDetection& out) const
{
  const double m0 = m.m0;
  const double cu = m.mu / m0, cv = m.mv / m0;
  const double c20 = m.muu / m0 - cu * cu, c11 = m.muv / m0 - cu * cv, c02 = m.mvv / m0 - cv * cv;
  const double theta_m = wrapAxisAngle(0.5 * std::atan2(2.0 * c11, c20 - c02));
  const double tr = c20 + c02, dd = std::sqrt(std::max(0.0, 0.25 * (c20 - c02) * (c20 - c02) + c11 * c11));
  const double lam1 = 0.5 * tr + dd, lam2 = std::max(0.0, 0.5 * tr - dd);
  out = LampDetection();
  out.area = comp.area;
  out.bbox_x = comp.x_min;
  out.bbox_y = comp.y_min;
  out.bbox_w = comp.x_max - comp.x_min + 1;
  out.bbox_h = comp.y_max - comp.y_min + 1;
  out.cog_u = m.ref.x + m.yu / m.y0;
  out.cog_v = m.ref.y + m.yv / m.y0;
  out.partial = m.partial;
  out.u = m.ref.x + cu;
  out.v = m.ref.y + cv;
  out.theta = theta_m;
  out.length = std::sqrt(12.0 * lam1);
  out.width = std::sqrt(12.0 * lam2);
}

//! Gauss-Newton iterations of a whole lamp's free rectangle fit (sigmas and reliability only;
//! the lamp itself is the moments' rectangle): it starts from the moments' rectangle, already
//! within a fraction of a pixel of the outline, so one step, without the points farther than
//! 1.5 px from it, is enough for the sigmas and the reliability (they differ slightly from those
//! of the converged fit; the lamp itself does not change).
constexpr int kWholeLampFitIterations = 1;

//! Sigmas and reliability of a fully visible lamp.
void LampDetectorImpl::scoreWholeLamp(LampDetection& out) const
{
  // Region moments are the estimate; the free rectangle fit of the outline only tells how
  // rectangular the blob is and how well the centre is determined.
  RectangleEstimate init;
  init.u = out.u;
  init.v = out.v;
  init.theta = out.theta;
  init.length = out.length;
  init.width = out.width;
  const RectangleEstimate fit = fitRectangle(edges.data(), edges.size(), init, false, 1.5, kWholeLampFitIterations);
  double su = 0.05, sv = 0.05, st = 0.0005;
  double rel = 0.9;
  if (fit.ok)
  {
    su = std::max(su, std::sqrt(std::max(0.0, fit.cov[0][0])));
    sv = std::max(sv, std::sqrt(std::max(0.0, fit.cov[1][1])));
    st = std::max(st, std::sqrt(std::max(0.0, fit.cov[2][2])));
    rel = std::exp(-0.5 * fit.rms * fit.rms) * (fit.inliers > 0 ? 1.0 : 0.5);
  }
  else
    rel = 0.5;
  // Size check against the nearest known lamp size: a wider lamp of the map is no outlier.
  // Sizes within edge_slack px count as equal (soft edges, blur).
  if (!shapes.empty())
    rel *= std::exp(-0.5 * knownSizeDistance2(out) / (0.1 * 0.1));
  out.reliability = std::clamp(rel, 0.0, 1.0);
  out.sigma_u = su;
  out.sigma_v = sv;
  out.sigma_theta = st;
  addSizeMismatchSigmas(out);
}

void LampDetectorImpl::addSizeMismatchSigmas(LampDetection& out) const
{
  const LampShape* nearest = nearestKnownShape(out, 0.0, nullptr);
  if (!nearest)
    return;
  const double slack = std::max(0.0, params.edge_slack);
  const double short_l = nearest->length_px - out.length, short_w = nearest->width_px - out.width;
  // Soft edges and blur move every side alike (each size within edge_slack): what the length
  // lacks beyond the width's lack is an end that is not the lamp's (the centre may lie half of it
  // away along the axis), what the width lacks beyond the length's a side (one tube of two:
  // across).
  const double uneven = short_l - short_w;
  const double cut_end = std::max(0.0, uneven - 2.0 * slack), cut_side = std::max(0.0, -uneven - 2.0 * slack);
  // Wider than the lamp: something beside it was measured too (across), and the axis may be
  // turned by that width over the length.
  const double wide = std::max(0.0, -short_w - slack);
  if (cut_end <= 0.0 && cut_side <= 0.0 && wide <= 0.0)
    return;
  const double along = 0.5 * cut_end, across = 0.5 * std::max(cut_side, wide);
  const double c = std::cos(out.theta), s = std::sin(out.theta);
  out.sigma_u = std::sqrt(out.sigma_u * out.sigma_u + along * along * c * c + across * across * s * s);
  out.sigma_v = std::sqrt(out.sigma_v * out.sigma_v + along * along * s * s + across * across * c * c);
  const double tilt = wide / std::max(1.0, out.length);
  out.sigma_theta = std::sqrt(out.sigma_theta * out.sigma_theta + tilt * tilt);
}

//! Sigmas and reliability of a partial lamp, whose visible part's moments are biased toward the
//! visible side; then, when a lamp size is known and enough of it is visible, recovery (paper
//! III-B): the known rectangle fitted to the visible sides replaces the moments.
void LampDetectorImpl::scorePartialLamp(const RunComponent& comp, double visible_area, LampDetection& out) const
{
  const LampShape* primary = shapes.empty() ? nullptr : &shapes.front();
  const double visible0 = primary ? std::min(1.0, visible_area / (primary->length_px * primary->width_px)) : 0.5;
  out.reliability = 0.2 * visible0;
  out.sigma_u = out.sigma_v = 0.5 * std::max(out.length, out.width) * (1.0 - visible0) + 1.0;
  out.sigma_theta = 0.2;
  if (!primary)
    return;
  if (geometric())
  {
    // Enough of the smallest known lamp is visible (rectified area, independent of where the
    // lens puts it).
    double smallest = std::numeric_limits<double>::infinity();
    for (const LampShape& sh : shapes)
      smallest = std::min(smallest, sh.length_px * sh.width_px);
    if (visible_area < params.recovery_area_fraction * smallest)
      return;
  }
  else if (comp.area < params.recovery_min_area * areaScale())
    return;

  if (edges.size() < 8)
    return;
  RectangleEstimate fit;
  const LampShape* chosen = nullptr;
  // The visible part in the frame of its moment axis, else of its long sides: a lamp cut
  // obliquely across a corner shows a trapezoid whose moment axis is off the lamp's by degrees,
  // and in that frame it can seem too wide for every known size. The moment frame stays first:
  // of two sizes whose widths differ by 10 % (random_world seed 3: 52.5 and 47.1 px), the visible
  // part of the wider, its outline a px inside its sides (soft edge), fits both in the frame of
  // its long sides, and the fit alone cannot tell them apart (unrecovered).
  LampDetection axis = out;
  bool found = fitKnownShape(visiblePart(axis), axis, fit, chosen);
  if (!found)
  {
    axis.theta = visibleAxis(out);
    found = fitKnownShape(visiblePart(axis), axis, fit, chosen);
  }
  if (!found)
    return;
  const double L = chosen->length_px, Wd = chosen->width_px;
  const double visible = std::min(1.0, visible_area / (L * Wd));
  out.u = fit.u;
  out.v = fit.v;
  out.theta = fit.theta;
  out.length = L;
  out.width = Wd;
  out.recovered = true;
  out.sigma_u = std::max(0.3, std::sqrt(std::max(0.0, fit.cov[0][0])));
  out.sigma_v = std::max(0.3, std::sqrt(std::max(0.0, fit.cov[1][1])));
  out.sigma_theta = std::max(0.005, std::sqrt(std::max(0.0, fit.cov[2][2])));
  out.reliability = std::clamp(0.7 * visible * std::exp(-0.5 * fit.rms * fit.rms), 0.0, 1.0);
}

const LampShape* LampDetectorImpl::nearestKnownShape(const LampDetection& out, double slack, double* d2) const
{
  const LampShape* nearest = nullptr;
  double best = std::numeric_limits<double>::infinity();
  for (const LampShape& sh : shapes)
  {
    const double dl = std::max(0.0, std::abs(out.length - sh.length_px) - slack) / sh.length_px;
    const double dw = std::max(0.0, std::abs(out.width - sh.width_px) - slack) / sh.width_px;
    if (dl * dl + dw * dw < best)
    {
      best = dl * dl + dw * dw;
      nearest = &sh;
    }
  }
  if (d2)
    *d2 = best;
  return nearest;
}

double LampDetectorImpl::knownSizeDistance2(const LampDetection& out) const
{
  double d2 = 0.0;
  nearestKnownShape(out, std::max(0.0, params.edge_slack), &d2);
  return d2;
}

double LampDetectorImpl::rectifiedArea(const RunComponent& comp) const
{
  const size_t centre = tables.index((comp.x_min + comp.x_max) / 2, (comp.y_min + comp.y_max) / 2);
  return comp.area * std::max(1e-3, static_cast<double>(tables.jacobian[centre]));
}

int LampDetectorImpl::areaVerdict(const RunComponent& comp) const
{
  if (!geometric())
  {
    const double scale = areaScale();
    if (comp.area < params.min_area * scale)
      return -1;
    return comp.area > params.max_area * scale ? 1 : 0;
  }
  const double area = rectifiedArea(comp);
  if (area < params.min_area_factor * expected->min_area)
    return -1;
  return area > params.max_area_factor * expected->max_area ? 1 : 0;
}

bool LampDetectorImpl::shapeFits(const LampDetection& out) const
{
  const ExpectedLampSize& e = *expected;
  const double tol = std::max(1.0, params.aspect_tolerance);
  if (out.partial)
  {
    // Only a piece is seen. A piece of a lamp is no wider (moment sides) than the lamp, so it
    // must fit inside the largest expected lamp: pieces of skylights do not.
    return !(e.max_width > 0.0 && out.width > tol * e.max_width) &&
           !(e.max_length > 0.0 && out.length > tol * e.max_length);
  }
  const VisiblePart vp = visiblePart(out);
  const double along = std::max(0.0, vp.amax - vp.amin), across = std::max(0.0, vp.bmax - vp.bmin);
  if (!(out.width > 0.0) || edges.size() < 8)
    return false;
  // Soft edges and blur move a lamp's sides by a pixel or two whatever its size: on a lamp a
  // few px wide that changes the aspect a lot, so the width is taken within +- edge_slack px.
  const double slack = std::max(0.0, params.edge_slack);
  const double aspect_lo = out.length / (out.width + slack);
  const double aspect_hi = out.length / std::max(0.5 * out.width, out.width - slack);
  if (e.max_aspect > 0.0 && (aspect_hi < e.min_aspect / tol || aspect_lo > e.max_aspect * tol))
    return false;
  // Fill: the rectangle with the region's second moments over the box of the outline.
  return along * across > 0.0 && out.length * out.width / (along * across) >= params.min_fill;
}

//! The outline and cut points of `out` in the frame of its moment axis.
VisiblePart LampDetectorImpl::visiblePart(const LampDetection& out) const
{
  VisiblePart vp;
  const double c = std::cos(out.theta), s = std::sin(out.theta);
  vp.c = c;
  vp.s = s;
  for (const EdgePoint& p : edges)
  {
    const double a = c * (p.u - out.u) + s * (p.v - out.v), b = -s * (p.u - out.u) + c * (p.v - out.v);
    vp.amin = std::min(vp.amin, a);
    vp.amax = std::max(vp.amax, a);
    vp.bmin = std::min(vp.bmin, b);
    vp.bmax = std::max(vp.bmax, b);
  }
  for (const EdgePoint& p : cut_points)
  {
    const double a = c * (p.u - out.u) + s * (p.v - out.v), b = -s * (p.u - out.u) + c * (p.v - out.v);
    vp.ca += a;
    vp.cb += b;
    vp.ca_min = std::min(vp.ca_min, a);
    vp.ca_max = std::max(vp.ca_max, a);
    vp.cb_min = std::min(vp.cb_min, b);
    vp.cb_max = std::max(vp.cb_max, b);
  }
  if (!cut_points.empty())
  {
    vp.ca /= cut_points.size();
    vp.cb /= cut_points.size();
  }
  return vp;
}

//! Largest angle (rad) between a partial lamp's moment axis and the axis of its visible long
//! sides, and the step (rad) of the search between them: a lamp cut obliquely across a corner
//! has its moment axis degrees off the lamp's (test_vision_recall's misses: 4 deg).
constexpr double kAxisSearchRad = 8.0 * M_PI / 180.0;
constexpr double kAxisStepRad = 0.25 * M_PI / 180.0;

//! Axis of the visible part of `out`: the direction within kAxisSearchRad of its moment axis
//! across which its outline points are narrowest (the lamp's long sides, whatever the cut
//! leaves of its area). Outline points only: the cut points are no sides.
double LampDetectorImpl::visibleAxis(const LampDetection& out) const
{
  double best = out.theta, best_width = std::numeric_limits<double>::infinity();
  const int steps = static_cast<int>(std::lround(kAxisSearchRad / kAxisStepRad));
  for (int i = 0; i <= 2 * steps; ++i)
  {
    const int k = (i % 2 == 0 ? 1 : -1) * ((i + 1) / 2);  // 0, -1, +1, -2, +2, ...: nearest first
    const double t = out.theta + k * kAxisStepRad, c = std::cos(t), s = std::sin(t);
    double bmin = std::numeric_limits<double>::infinity(), bmax = -bmin;
    for (const EdgePoint& p : edges)
    {
      const double b = -s * (p.u - out.u) + c * (p.v - out.v);
      bmin = std::min(bmin, b);
      bmax = std::max(bmax, b);
    }
    // ties (a whole side in view either way) keep the angle nearest the moment axis
    if (bmax - bmin < best_width - 1e-6)
    {
      best_width = bmax - bmin;
      best = t;
    }
  }
  return wrapAxisAngle(best);
}

//! True when the cut points (mean `mean`, extent lo..hi along one axis) show the visible part
//! cut at one of its ends lo_end..hi_end on that axis: their mean off the middle (an end cut),
//! or some of them at an end (an oblique cut across a corner and a side).
//! (px) cut points this close to an end of the visible part are at that end.
constexpr double kCutAtEndPx = 3.0;

static bool cutAtAnEnd(double mean, double lo, double hi, double lo_end, double hi_end)
{
  if (!(lo <= hi))
    return false;  // no cut points
  return std::abs(mean - 0.5 * (lo_end + hi_end)) >= 0.25 * (hi_end - lo_end) || lo <= lo_end + kCutAtEndPx ||
         hi >= hi_end - kCutAtEndPx;
}

//! (fraction of the known width) largest inset of a lamp's outline from its known sides: a
//! diffuser's soft edge and blur move every side in by up to half their ramp. No more than the
//! difference between lamp sizes (a narrow lamp must not pass for a wide one moved in).
constexpr double kMaxInsetFraction = 0.125;

//! Fits each known lamp size to the visible sides, starting from the visible axis with the
//! rectangle slid away from the cut along each axis that is too short. With several sizes, a
//! size is a candidate only if the visible part fits inside it and every axis it would extend
//! is cut on that side (an end cut must not widen a narrow lamp); of the candidates the best fit
//! wins, and two sizes that fit equally well but put the centre in different places leave the
//! lamp unrecovered (a wrong centre would mislabel the lamp). True with `fit` and `chosen` set
//! when one size wins.
bool LampDetectorImpl::fitKnownShape(const VisiblePart& vp, const LampDetection& out, RectangleEstimate& fit,
                                     const LampShape*& chosen) const
{
  const double amin = vp.amin, amax = vp.amax, bmin = vp.bmin, bmax = vp.bmax, ca = vp.ca, cb = vp.cb;
  const bool several = shapes.size() > 1;
  chosen = nullptr;
  bool ambiguous = false;
  for (const LampShape& sh : shapes)
  {
    const double L = sh.length_px, Wd = sh.width_px;
    // An axis shorter than the known side only by the outline's inset on both sides is whole.
    const double inset2 = 2.0 * kMaxInsetFraction * Wd;
    const bool short_a = amax - amin < L - 1.0 - inset2, short_b = bmax - bmin < Wd - 1.0 - inset2;
    if (several)
    {
      const double tol_a = std::max(2.0, 0.1 * L), tol_b = std::max(2.0, 0.1 * Wd);
      if (amax - amin > L + tol_a || bmax - bmin > Wd + tol_b)
        continue;
      if (short_a && !cutAtAnEnd(ca, vp.ca_min, vp.ca_max, amin, amax))
        continue;
      if (short_b && !cutAtAnEnd(cb, vp.cb_min, vp.cb_max, bmin, bmax))
        continue;
    }
    RectangleEstimate f;
    if (!fitOneShape(sh, vp, out, f))
    {
      // A size the visible part allows but that cannot be fitted is not ruled out either.
      ambiguous = ambiguous || several;
      continue;
    }
    if (!chosen)
    {
      fit = f;
      chosen = &sh;
      continue;
    }
    const bool better = f.rms < fit.rms;
    const RectangleEstimate& lo = better ? f : fit;
    const RectangleEstimate& hi = better ? fit : f;
    if (hi.rms <= 1.5 * lo.rms + 0.3 && std::hypot(hi.u - lo.u, hi.v - lo.v) > 1.0)
      ambiguous = true;
    if (better)
    {
      fit = f;
      chosen = &sh;
    }
  }
  return chosen && !ambiguous;
}

//! The known rectangle `sh` fitted to the visible sides, slid away from the cut along each axis
//! that is too short. The side of the cut is a guess from the cut points (a corner cut puts
//! them on both sides), so both slides are tried along a short axis; of the fits whose unseen
//! part lies out of view, the one with the smallest RMS wins. True with `fit` set.
//! (px^2) largest centre variance of a recovered lamp: more means its visible sides leave the
//! centre free along a direction (a cut at both ends), not a measurement.
constexpr double kMaxRecoveredVariance = 1.0;

bool LampDetectorImpl::fitOneShape(const LampShape& sh, const VisiblePart& vp, const LampDetection& out,
                                   RectangleEstimate& fit) const
{
  const double L = sh.length_px, Wd = sh.width_px;
  const bool short_a = vp.amax - vp.amin < L - 1.0, short_b = vp.bmax - vp.bmin < Wd - 1.0;
  // An axis cut at both ends (beyond the outline's inset) leaves the centre free along it.
  const double inset2 = 2.0 * kMaxInsetFraction * Wd, tol = kCutAtEndPx;
  if ((vp.amax - vp.amin < L - 1.0 - inset2 && vp.ca_min <= vp.amin + tol && vp.ca_max >= vp.amax - tol) ||
      (vp.bmax - vp.bmin < Wd - 1.0 - inset2 && vp.cb_min <= vp.bmin + tol && vp.cb_max >= vp.bmax - tol))
    return false;
  // Candidate centres along each axis, the cut points' guess first.
  const double a_mid = 0.5 * (vp.amin + vp.amax), b_mid = 0.5 * (vp.bmin + vp.bmax);
  const double a_lo = vp.amin + 0.5 * L, a_hi = vp.amax - 0.5 * L;
  const double b_lo = vp.bmin + 0.5 * Wd, b_hi = vp.bmax - 0.5 * Wd;
  const double as[2] = { vp.ca > 0 ? a_lo : a_hi, vp.ca > 0 ? a_hi : a_lo };
  const double bs[2] = { vp.cb > 0 ? b_lo : b_hi, vp.cb > 0 ? b_hi : b_lo };
  bool found = false;
  for (int ia = 0; ia < (short_a ? 2 : 1); ++ia)
    for (int ib = 0; ib < (short_b ? 2 : 1); ++ib)
    {
      const double a0 = short_a ? as[ia] : a_mid, b0 = short_b ? bs[ib] : b_mid;
      RectangleEstimate init;
      init.theta = out.theta;
      init.u = out.u + vp.c * a0 - vp.s * b0;
      init.v = out.v + vp.s * a0 + vp.c * b0;
      init.length = L;
      init.width = Wd;
      const RectangleEstimate f = fitShapeAt(init, vp, out);
      if (!f.ok)
        continue;
      if (found)
      {
        // two starts that fit about as well in different places: the sides do not fix the centre
        const double lo = std::min(f.rms, fit.rms), hi = std::max(f.rms, fit.rms);
        if (hi <= 1.5 * lo + 0.3 && std::hypot(f.u - fit.u, f.v - fit.v) > 1.0)
          return false;
      }
      if (!found || f.rms < fit.rms)
        fit = f;
      found = true;
    }
  return found;
}

//! The known rectangle `init` fitted from this start: first with its sides free to lie inside
//! (or outside) the known ones by one common inset (soft edges), which needs three sides in
//! view; when they leave the inset free (a corner cut showing one end and one long side), at
//! the known size. Accepted only when the visible sides fix the centre (a lamp cut at both ends
//! slides along its axis) and the unseen part lies out of view; ok = false otherwise.
RectangleEstimate LampDetectorImpl::fitShapeAt(const RectangleEstimate& init, const VisiblePart& vp,
                                               const LampDetection& out) const
{
  const auto accepted = [&](const RectangleEstimate& f) {
    return f.ok && std::max(f.cov[0][0], f.cov[1][1]) < kMaxRecoveredVariance && unseenPartOutOfView(f, vp, out);
  };
  RectangleEstimate f = fitInsetRectangle(edges.data(), edges.size(), init, kMaxInsetFraction * init.width);
  if (accepted(f))
  {
    f.length = init.length;  // the lamp is the known rectangle at the fitted centre
    f.width = init.width;
    return f;
  }
  f = fitRectangle(edges.data(), edges.size(), init, true);
  f.ok = accepted(f);
  return f;
}

//! True when every corner of `f` that lies beyond the visible part of `out` (by more than 2 px)
//! is out of the camera's view: a lamp there would have been seen.
bool LampDetectorImpl::unseenPartOutOfView(const RectangleEstimate& f, const VisiblePart& vp,
                                           const LampDetection& out) const
{
  const double c = std::cos(f.theta), s = std::sin(f.theta), hl = 0.5 * f.length, hw = 0.5 * f.width;
  const double margin = 2.0, inner = 3.0;
  for (const double sl : { -1.0, 1.0 })
    for (const double sw : { -1.0, 1.0 })
    {
      const Point2d p{ f.u + sl * hl * c - sw * hw * s, f.v + sl * hl * s + sw * hw * c };
      const double a = vp.c * (p.x - out.u) + vp.s * (p.y - out.v), b = -vp.s * (p.x - out.u) + vp.c * (p.y - out.v);
      if (a >= vp.amin - margin && a <= vp.amax + margin && b >= vp.bmin - margin && b <= vp.bmax + margin)
        continue;  // seen
      const Point2d raw = rectifiedToRaw(p);
      if (!(raw.x >= inner && raw.y >= inner && raw.x <= camera.width - 1 - inner && raw.y <= camera.height - 1 - inner))
        continue;  // out of the image
      const int x = static_cast<int>(std::lround(raw.x)), y = static_cast<int>(std::lround(raw.y));
      if ((tables.flags[tables.index(x, y)] & kLensValid) && !(tables.flags[tables.index(x, y)] & kLensNearEdge))
        return false;
    }
  return true;
}

// --- LampDetector ---------------------------------------------------------------------------------

LampDetector::LampDetector() : impl_(std::make_unique<LampDetectorImpl>()) {}
LampDetector::~LampDetector() = default;

void LampDetector::setParams(const LampDetectorParams& p)
{
  const bool rebuild = impl_->has_camera && p.border_margin != impl_->params.border_margin;
  impl_->params = p;
  if (rebuild)
    impl_->buildTables();
}

const LampDetectorParams& LampDetector::params() const { return impl_->params; }

void LampDetector::setCamera(const CameraModel& camera)
{
  if (impl_->has_camera && !impl_->error_map && camera == impl_->camera)
    return;
  const std::string err = camera.validate();
  if (!err.empty())
    throw std::invalid_argument("LampDetector::setCamera: " + err);
  if (camera.width > std::numeric_limits<int16_t>::max() || camera.height > std::numeric_limits<int16_t>::max())
    throw std::invalid_argument("LampDetector::setCamera: image size " + std::to_string(camera.width) + "x" +
                                std::to_string(camera.height) + " is too large");
  impl_->error_map.reset();
  impl_->camera = camera;
  impl_->build();
  impl_->has_camera = true;
}

void LampDetector::setErrorMap(const std::shared_ptr<const ErrorMap>& map)
{
  if (!map)
    throw std::invalid_argument("LampDetector::setErrorMap: no error map");
  if (impl_->has_camera && impl_->error_map == map)
    return;
  const std::string err = map->validate();
  if (!err.empty())
    throw std::invalid_argument("LampDetector::setErrorMap: " + err);
  const CameraModel ideal = map->idealCamera();
  if (const std::string cam_err = ideal.validate(); !cam_err.empty())
    throw std::invalid_argument("LampDetector::setErrorMap: ideal camera: " + cam_err);
  if (ideal.width > std::numeric_limits<int16_t>::max() || ideal.height > std::numeric_limits<int16_t>::max())
    throw std::invalid_argument("LampDetector::setErrorMap: image size too large");
  impl_->error_map = map;
  impl_->camera = ideal;
  impl_->build();
  impl_->has_camera = true;
}

const ErrorMap* LampDetector::errorMap() const { return impl_->error_map.get(); }

bool LampDetector::hasCamera() const { return impl_->has_camera; }
const CameraModel& LampDetector::camera() const { return impl_->camera; }
void LampDetector::setLampShape(const std::optional<LampShape>& shape)
{
  impl_->shapes.clear();
  if (shape && shape->length_px > 0.0 && shape->width_px > 0.0)
    impl_->shapes.push_back(*shape);
}

void LampDetector::setExpectedLampSize(const std::optional<ExpectedLampSize>& expected)
{
  impl_->expected = expected;
}

const std::optional<ExpectedLampSize>& LampDetector::expectedLampSize() const { return impl_->expected; }

void LampDetector::setLampShapes(const std::vector<LampShape>& shapes)
{
  impl_->shapes.clear();
  for (const LampShape& sh : shapes)
    if (sh.length_px > 0.0 && sh.width_px > 0.0)
      impl_->shapes.push_back(sh);
}
const DetectorStats& LampDetector::lastStats() const { return impl_->stats; }

void LampDetector::detect(const GrayView& image, std::vector<LampDetection>& lamps)
{
  lamps.clear();
  LampDetectorImpl& d = *impl_;
  if (!d.has_camera)
    throw std::logic_error("LampDetector::detect: no camera set (call setCamera first)");
  if (image.width != d.camera.width || image.height != d.camera.height || !image.data ||
      image.step < static_cast<size_t>(image.width))
    throw std::invalid_argument("LampDetector::detect: image " + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + " (step " + std::to_string(image.step) +
                                ") does not match the camera's " + std::to_string(d.camera.width) + "x" +
                                std::to_string(d.camera.height));
  d.stats = DetectorStats();
  const int threshold = chooseThreshold(image, d.params, d.histogram.data(), &d.stats.background);
  d.stats.threshold_used = threshold;
  d.labeler.label(image, threshold);
  d.stats.components = static_cast<int>(d.labeler.components().size());
  d.measureTubePairs(image, lamps);
  for (std::size_t i = 0; i < d.labeler.components().size(); ++i)
  {
    const RunComponent& comp = d.labeler.components()[i];
    if (d.used[i])
      continue;
    const int verdict = d.areaVerdict(comp);
    if (verdict != 0)
    {
      ++(verdict < 0 ? d.stats.rejected_small : d.stats.rejected_large);
      continue;
    }
    LampDetection det;
    if (!d.measure(image, comp, det))
    {
      ++(d.shape_rejected ? d.stats.rejected_shape : d.stats.rejected_small);
      continue;
    }
    d.addLamp(det, lamps);
  }
}

namespace
{
//! Whether a and b are one lamp measured twice: axes within 10 deg, centres less than half the
//! narrower width apart across the axis and less than half the shorter length along it (their
//! rectangles overlap; distinct lamps, even of twin rows or end to end in a row, do not). A ring
//! of glare that ends short of the image border is shorter than the lamp it surrounds, its centre
//! off along the axis.
bool sameLamp(const LampDetection& a, const LampDetection& b)
{
  const double dt = std::fabs(wrapAxisAngle(a.theta - b.theta));
  const double du = b.u - a.u, dv = b.v - a.v, c = std::cos(a.theta), s = std::sin(a.theta);
  const double along = std::fabs(du * c + dv * s), across = std::fabs(dv * c - du * s);
  return across < 0.5 * std::min(a.width, b.width) && along < 0.5 * std::min(a.length, b.length) &&
         dt < 10.0 * M_PI / 180.0;
}

//! Whether a is the core of the lamp b's ring surrounds: the two are one lamp (sameLamp) and a's
//! raw box is the smaller. The ring lies around the core, its box beyond the core's by the glare
//! on every side but where the image border cuts both (the ring then may end a few px short of
//! the border, the core does not).
bool coreOf(const LampDetection& a, const LampDetection& b)
{
  return static_cast<long>(a.bbox_w) * a.bbox_h < static_cast<long>(b.bbox_w) * b.bbox_h;
}
}  // namespace

void LampDetectorImpl::addLamp(const LampDetection& det, std::vector<LampDetection>& lamps)
{
  // Two components of one lamp (its core and a ring of glare around it) can each be measured as
  // that lamp: one lamp is reported once, by its better measurement.
  for (LampDetection& l : lamps)
    if (sameLamp(l, det))
    {
      ++stats.rejected_duplicate;
      // The core stays, whole or cut by the border: the ring's outline is the glare's, trimmed
      // to the lamp's edge, and where the border cuts the lamp the ring may end short of it and
      // take the lamp for whole (its centre then lies up to half a lamp off).
      if (coreOf(det, l))
      {
        stats.partial += (det.partial ? 1 : 0) - (l.partial ? 1 : 0);
        stats.recovered += (det.recovered ? 1 : 0) - (l.recovered ? 1 : 0);
        l = det;
      }
      return;
    }
  lamps.push_back(det);
  ++stats.lamps;
  stats.partial += det.partial ? 1 : 0;
  stats.recovered += det.recovered ? 1 : 0;
}

//! Two tubes of one lamp with a dim gap between them are two components. Two components whose
//! boxes lie within half the widest expected lamp of each other and whose hull (gap included:
//! the tubes alone of a lamp with a wide gap and louvre bars cover half its area) has a lamp's
//! area are measured as one (that hull); the union must then pass the same
//! shape tests as any lamp (aspect, fill: two blobs side by side that are no rectangle fail), and
//! a cut union must be completed from the known shape. Two too-small components are paired so.
//! A component big enough to be a lamp on its own (a map with a narrow single-tube lamp makes
//! each tube of its two-tube lamps one) is paired only with known lamp shapes, when the union is
//! whole and closer to a known shape than either part (pairedSizeFits).
namespace
{
//! Pixels between the bounding boxes of a and b (0 when they overlap or touch).
int boxGap(const RunComponent& a, const RunComponent& b)
{
  const int dx = std::max({ 0, b.x_min - a.x_max, a.x_min - b.x_max });
  const int dy = std::max({ 0, b.y_min - a.y_max, a.y_min - b.y_max });
  return std::max(dx, dy);
}

//! Axis of a component from the second moments of its pixels (raw image).
struct ComponentAxis
{
  double cx = 0.0, cy = 0.0;  //!< centroid (px)
  double angle = 0.0;         //!< direction of the long axis (rad, mod pi)
  double length = 0.0;        //!< length of the equivalent rectangle along the axis (px)
  double elongation = 1.0;    //!< sqrt of the ratio of the moments' eigenvalues (>= 1)
};

ComponentAxis axisOf(const RunLabeler& labeler, const RunComponent& c)
{
  double n = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0, syy = 0.0, sxy = 0.0;
  auto squares = [](double k) { return k * (k + 1.0) * (2.0 * k + 1.0) / 6.0; };  // 0^2 + ... + k^2
  for (int32_t r = c.first_run; r >= 0; r = labeler.runs()[r].next)
  {
    const PixelRun& run = labeler.runs()[r];
    const double cnt = run.x1 - run.x0, y = run.y;
    const double x_sum = cnt * (run.x0 + run.x1 - 1) * 0.5;
    n += cnt;
    sx += x_sum;
    sy += cnt * y;
    sxx += squares(run.x1 - 1.0) - squares(run.x0 - 1.0);
    syy += cnt * y * y;
    sxy += y * x_sum;
  }
  ComponentAxis a;
  if (n <= 0.0)
    return a;
  a.cx = sx / n;
  a.cy = sy / n;
  const double mxx = sxx / n - a.cx * a.cx + 1.0 / 12.0, myy = syy / n - a.cy * a.cy + 1.0 / 12.0;
  const double mxy = sxy / n - a.cx * a.cy;
  const double mean = 0.5 * (mxx + myy), diff = std::hypot(0.5 * (mxx - myy), mxy);
  const double major = mean + diff, minor = std::max(mean - diff, 1e-9);
  a.angle = 0.5 * std::atan2(2.0 * mxy, mxx - myy);
  a.length = std::sqrt(12.0 * major);
  a.elongation = std::sqrt(major / minor);
  return a;
}

//! Elongation from which a component's axis counts (a tube is a strip; a square blob has none).
constexpr double kTubeElongation = 2.0;
//! Largest angle between the axes of two tubes of one lamp (lens distortion bends them apart a
//! little at the image border).
constexpr double kTubeAngleTolerance = 10.0 * M_PI / 180.0;

//! Two strips can be the tubes of one lamp only side by side: parallel, of similar length, their
//! centres offset across their axes (two bright signs at an angle, or one behind the other, are
//! not). Components without a clear axis are not judged here (the union's shape tests are).
bool tubesSideBySide(const RunLabeler& labeler, const RunComponent& a, const RunComponent& b)
{
  const ComponentAxis ta = axisOf(labeler, a), tb = axisOf(labeler, b);
  if (ta.elongation < kTubeElongation || tb.elongation < kTubeElongation)
    return true;
  if (std::fabs(wrapAxisAngle(ta.angle - tb.angle)) > kTubeAngleTolerance)
    return false;
  const double shorter = std::min(ta.length, tb.length), longer = std::max(ta.length, tb.length);
  if (shorter < 0.7 * longer)
    return false;
  const double along = std::fabs((tb.cx - ta.cx) * std::cos(ta.angle) + (tb.cy - ta.cy) * std::sin(ta.angle));
  return along <= 0.25 * longer;
}

//! a with the area and bounding box of a and b together (its own run list: b's is the partner).
RunComponent unionOf(const RunComponent& a, const RunComponent& b)
{
  RunComponent u = a;
  u.area = a.area + b.area;
  u.x_min = std::min(a.x_min, b.x_min);
  u.y_min = std::min(a.y_min, b.y_min);
  u.x_max = std::max(a.x_max, b.x_max);
  u.y_max = std::max(a.y_max, b.y_max);
  return u;
}
}  // namespace

void LampDetectorImpl::measureTubePairs(const GrayView& img, std::vector<LampDetection>& lamps)
{
  const auto& comps = labeler.components();
  if (used.size() < comps.size())
    used.resize(comps.size());  // not reached: sized to the labeler's capacity in build()
  std::fill(used.begin(), used.begin() + static_cast<std::ptrdiff_t>(comps.size()), 0);
  if (!geometric() || !params.pair_tubes)
    return;
  const double gap = std::max(2.0, 0.5 * expected->max_width);
  // -1 too small, 0 a lamp on its own, +1 too large; 0 takes part only with known shapes.
  auto pairable = [&](int verdict) { return verdict < 0 || (verdict == 0 && !shapes.empty()); };
  pair_candidates.clear();
  for (std::size_t i = 0; i < comps.size() && pair_candidates.size() < kMaxPairedComponents; ++i)
    if (rectifiedArea(comps[i]) >= kMinTubeArea * expected->min_area && pairable(areaVerdict(comps[i])))
      pair_candidates.push_back(i);
  const std::size_t n = pair_candidates.size();
  for (std::size_t ci = 0; ci < n; ++ci)
  {
    const std::size_t i = pair_candidates[ci];
    const int va = areaVerdict(comps[i]);
    for (std::size_t cj = ci + 1; cj < n && !used[i]; ++cj)
    {
      const std::size_t j = pair_candidates[cj];
      const RunComponent& a = comps[i];
      const RunComponent& b = comps[j];
      if (used[j])
        continue;
      const int vb = areaVerdict(b);
      if (boxGap(a, b) > gap || !tubesSideBySide(labeler, a, b))
        continue;
      const RunComponent u = unionOf(a, b);
      partner_first_run = b.first_run;
      if (areaVerdict(hullOf(img, u)) != 0)
      {
        partner_first_run = -1;
        continue;
      }
      LampDetection det;
      const bool ok = measure(img, u, det);
      partner_first_run = -1;
      // A cut pair is kept only when completed from the known shape: the moments of its
      // visible part lie up to half a lamp off, and a pair of tubes makes a wide part.
      if (!ok || (det.partial && !det.recovered))
        continue;
      if ((va == 0 || vb == 0) && !pairedSizeFits(img, det, va == 0 ? &a : nullptr, vb == 0 ? &b : nullptr))
        continue;
      used[i] = used[j] = 1;
      addLamp(det, lamps);
    }
  }
}

RunComponent LampDetectorImpl::hullOf(const GrayView& img, const RunComponent& comp)
{
  const Window win = componentWindow(comp, img.width, img.height);
  rowHull(comp, win);
  RunComponent h = comp;
  h.area = 0;
  for (int y = win.lo; y <= win.hi; ++y)
    h.area += hull[y].empty() ? 0 : static_cast<uint32_t>(hull[y].b - hull[y].a + 1);
  return h;
}

//! Largest relative size difference (root of knownSizeDistance2) of a union of two components
//! that are each a lamp on their own by area, for the union to be one lamp.
constexpr double kPairedSizeTolerance = 0.25;

bool LampDetectorImpl::pairedSizeFits(const GrayView& img, const LampDetection& joint, const RunComponent* a,
                                      const RunComponent* b)
{
  if (joint.partial)
    return false;  // a recovered union has the known size whatever its parts are
  const double d2 = knownSizeDistance2(joint);
  if (!(d2 <= kPairedSizeTolerance * kPairedSizeTolerance))
    return false;
  for (const RunComponent* part : { a, b })
  {
    LampDetection alone;
    if (part && measure(img, *part, alone) && knownSizeDistance2(alone) <= d2)
      return false;  // this part alone is as good a lamp as the union
  }
  return true;
}

void LampDetector::rectify(const GrayView& image, uint8_t* out, size_t out_step) const
{
  const LampDetectorImpl& d = *impl_;
  if (!d.has_camera)
    throw std::logic_error("LampDetector::rectify: no camera set");
  if (image.width != d.camera.width || image.height != d.camera.height || !image.data || !out)
    throw std::invalid_argument("LampDetector::rectify: image size does not match the camera");
  const cv::Mat src(image.height, image.width, CV_8UC1, const_cast<uint8_t*>(image.data), image.step);
  cv::Mat dst(image.height, image.width, CV_8UC1, out, out_step);
  cv::remap(src, dst, d.rect_map1, d.rect_map2, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
}

}  // namespace ceiling_lamp_nav

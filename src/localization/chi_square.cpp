#include "ceiling_lamp_nav/localization/chi_square.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ceiling_lamp_nav
{
namespace
{
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Series expansion of P(a, x), converges fast for x < a + 1.
double gammaPSeries(double a, double x)
{
  double term = 1.0 / a, sum = term;
  for (int n = 1; n < 1000000; ++n)
  {
    term *= x / (a + n);
    sum += term;
    if (std::abs(term) < std::abs(sum) * 1e-16)
      break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

// Continued fraction for Q(a, x) = 1 - P(a, x) (modified Lentz), converges fast for x > a + 1.
double gammaQContinuedFraction(double a, double x)
{
  constexpr double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 1000000; ++i)
  {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny)
      d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny)
      c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-16)
      break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

double chiSquarePdf(double x, double dof)
{
  const double k = 0.5 * dof;
  return std::exp((k - 1.0) * std::log(x) - 0.5 * x - k * std::log(2.0) - std::lgamma(k));
}
}  // namespace

double regularizedGammaP(double a, double x)
{
  if (!(a > 0.0) || !(x >= 0.0) || !std::isfinite(a))
    return kNaN;
  if (x == 0.0)
    return 0.0;
  if (std::isinf(x))
    return 1.0;
  if (x < a + 1.0)
    return gammaPSeries(a, x);
  return 1.0 - gammaQContinuedFraction(a, x);
}

double chiSquareCdf(double x, double dof)
{
  if (!(dof > 0.0))
    return kNaN;
  if (x <= 0.0)
    return 0.0;
  return regularizedGammaP(0.5 * dof, 0.5 * x);
}

double normalQuantile(double p)
{
  if (!(p > 0.0 && p < 1.0))
    return kNaN;
  // Acklam's algorithm.
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01,  -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double plow = 0.02425;
  double x;
  if (p < plow)
  {
    const double q = std::sqrt(-2.0 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  else if (p <= 1.0 - plow)
  {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  }
  else
  {
    const double q = std::sqrt(-2.0 * std::log(1.0 - p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  // One Halley step on the exact CDF brings the 1e-9 approximation to machine precision.
  const double e = 0.5 * std::erfc(-x / std::sqrt(2.0)) - p;
  const double u = e * std::sqrt(2.0 * M_PI) * std::exp(0.5 * x * x);
  return x - u / (1.0 + 0.5 * x * u);
}

double chiSquareQuantileWilsonHilferty(double p, double dof)
{
  if (!(p > 0.0 && p < 1.0) || !(dof > 0.0))
    return kNaN;
  const double z = normalQuantile(p);
  const double h = 2.0 / (9.0 * dof);
  const double base = 1.0 - h + z * std::sqrt(h);
  return base > 0.0 ? dof * base * base * base : 0.0;
}

double chiSquareQuantile(double p, double dof)
{
  if (!(p > 0.0 && p < 1.0) || !(dof > 0.0) || !std::isfinite(dof))
    return kNaN;
  const double wh = chiSquareQuantileWilsonHilferty(p, dof);
  if (dof > 2e6)
    return wh;

  // Bracket [lo, hi] with cdf(lo) <= p <= cdf(hi), then Newton steps kept inside the bracket.
  double lo = 0.0, hi = std::max(1.0, 2.0 * dof);
  while (chiSquareCdf(hi, dof) < p)
  {
    lo = hi;
    hi *= 2.0;
  }
  double x = (wh > lo && wh < hi) ? wh : 0.5 * (lo + hi);
  for (int it = 0; it < 200; ++it)
  {
    const double f = chiSquareCdf(x, dof) - p;
    if (f < 0.0)
      lo = x;
    else
      hi = x;
    const double pdf = chiSquarePdf(x, dof);
    double next = (pdf > 0.0 && std::isfinite(pdf)) ? x - f / pdf : 0.5 * (lo + hi);
    if (!(next > lo && next < hi))
      next = 0.5 * (lo + hi);
    if (std::abs(next - x) <= 1e-14 * std::max(x, 1e-300) || hi - lo <= 1e-15 * hi)
      return next;
    x = next;
  }
  return x;
}

std::pair<double, double> averageNeesBounds(double samples, std::size_t dof, double confidence)
{
  if (!(samples > 0.0) || !std::isfinite(samples) || dof == 0 || !(confidence > 0.0 && confidence < 1.0))
    return {kNaN, kNaN};
  const double n = samples;
  const double k = static_cast<double>(dof) * n;
  return {chiSquareQuantile(0.5 * (1.0 - confidence), k) / n, chiSquareQuantile(0.5 * (1.0 + confidence), k) / n};
}

}  // namespace ceiling_lamp_nav

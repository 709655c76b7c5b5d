#include "ceiling_lamp_nav/geometry/angles.h"

#include <cmath>

namespace ceiling_lamp_nav
{

double wrapAngle(double a)
{
  a = std::remainder(a, 2.0 * M_PI);  // [-pi, pi]
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

double wrapAxisAngle(double a)
{
  if (!std::isfinite(a))
    return 0.0;
  a = std::fmod(a + M_PI / 2.0, M_PI);  // (-pi, pi)
  if (a <= 0.0)
    a += M_PI;  // (0, pi]
  return a - M_PI / 2.0;
}

}  // namespace ceiling_lamp_nav

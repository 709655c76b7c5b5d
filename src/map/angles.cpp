#include "ceiling_lamp_nav/map/angles.h"

#include <cmath>

namespace ceiling_lamp_nav
{

double wrapAngle(double a)
{
  a = std::remainder(a, 2.0 * M_PI);  // [-pi, pi]
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

}  // namespace ceiling_lamp_nav

#include "ceiling_lamp_nav/calibration/grid_calibration.h"

#include <cmath>
#include <sstream>

namespace ceiling_lamp_nav
{

std::string GridSpec::validate() const
{
  std::ostringstream why;
  if (rows < 2)
    why << "rows=" << rows << " must be at least 2; ";
  if (cols < 2)
    why << "cols=" << cols << " must be at least 2; ";
  if (!(spacing > 0.0) || !std::isfinite(spacing))
    why << "spacing=" << spacing << " must be a positive length (m); ";
  if (!(distance > 0.0) || !std::isfinite(distance))
    why << "distance=" << distance << " must be a positive length (m); ";
  std::string s = why.str();
  if (s.size() >= 2)
    s.resize(s.size() - 2);
  return s;
}

int GridDetection::foundCount() const
{
  int n = 0;
  for (const GridNode& node : nodes)
    n += node.found ? 1 : 0;
  return n;
}

}  // namespace ceiling_lamp_nav

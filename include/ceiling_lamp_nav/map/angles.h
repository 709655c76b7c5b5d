#pragma once
//! @file angles.h
//! @brief The one angle wrap of the package (map, simulator, localization, scoring).

namespace ceiling_lamp_nav
{

//! @brief Wraps an angle (rad) into (-pi, pi].
double wrapAngle(double a);

}  // namespace ceiling_lamp_nav

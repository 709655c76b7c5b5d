#pragma once
//! @file angles.h
//! @brief The package's angle wraps (map, vision, simulator, localization, scoring). Radians.

namespace ceiling_lamp_nav
{

//! @brief Wraps an angle (rad) into (-pi, pi].
double wrapAngle(double a);

//! @brief Wraps the angle of an undirected axis (rad) into (-pi/2, pi/2]: a lamp's long axis
//! looks the same turned by pi. Non-finite input gives 0.
double wrapAxisAngle(double a);

}  // namespace ceiling_lamp_nav

#pragma once
//! @file reference_lenses.h
//! @brief The named lenses of the package, one definition each. They describe simulated
//! webcams (the renderer, the scenarios, tests and benchmarks), not a real camera: a real robot
//! uses the calibration in config/camera_*.yaml. Pixel centres at integer coordinates.

#include "ceiling_lamp_nav/vision/camera_model.h"

namespace ceiling_lamp_nav
{

//! @brief The wide cheap webcam the vision accuracy tests and benchmarks are measured with:
//! 352x288, f 330 px, strong barrel distortion (k1 -0.28, k2 0.07), no tangential terms, and a
//! rectified frame P with f 285 px that keeps the corners of the raw image. A 1.2 x 0.3 m lamp
//! 2.5 m above it covers ~6300 raw pixels at the image centre, as in the paper.
CameraModel referenceWideLens();
//! @brief The same lens at another image size of the same sensor: focal lengths scaled by
//! width / 352, principal point at the image centre. @throws std::invalid_argument for a size <= 0.
CameraModel referenceWideLens(int width, int height);

//! @brief referenceWideLens() with small decentring (tangential) terms p1 0.001, p2 -0.0005:
//! for tests of the full plumb_bob model.
CameraModel decenteredWideLens();

//! @brief The lens of a simulation scenario that names none (camera.lens / camera.intrinsics
//! absent): 352x288, f 312 px (8 mm per pixel at 2.5 m, as in the paper), k1 -0.20, k2 0.05, p1 0.0005, p2 -0.0003; P = K.
CameraModel scenarioDefaultLens();

}  // namespace ceiling_lamp_nav

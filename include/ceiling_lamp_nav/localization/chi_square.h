#pragma once
//! @file chi_square.h
//! @brief Chi-square distribution functions for covariance-consistency tests (NEES), ROS-free.
//! Implemented here (regularized incomplete gamma, Newton inversion) so that the scorer has no
//! dependency on a statistics library.

#include <cstddef>
#include <utility>

namespace ceiling_lamp_nav
{

//! @brief Regularized lower incomplete gamma function P(a, x) for a > 0, x >= 0.
//! @return NaN for invalid arguments.
double regularizedGammaP(double a, double x);

//! @brief CDF of the chi-square distribution with `dof` (> 0) degrees of freedom at `x`.
double chiSquareCdf(double x, double dof);

//! @brief Quantile of the standard normal distribution, p in (0, 1) (Acklam's rational
//! approximation refined by one Halley step: about 1e-15 relative error).
double normalQuantile(double p);

//! @brief Wilson-Hilferty approximation of the chi-square quantile: good to about 1e-4 relative
//! for dof >= 30 and better for larger dof.
double chiSquareQuantileWilsonHilferty(double p, double dof);

//! @brief Chi-square quantile (inverse CDF), p in (0, 1), dof > 0: Newton iterations on the
//! incomplete gamma function started from Wilson-Hilferty and safeguarded by bisection (relative
//! error about 1e-12); for dof above 2e6 the Wilson-Hilferty value itself (relative error < 1e-9
//! there). @return NaN for invalid arguments.
double chiSquareQuantile(double p, double dof);

//! @brief Two-sided bounds of the average NEES of `samples` independent samples of a
//! `dof`-dimensional consistent estimator: (chi2inv((1-c)/2, dof*N)/N, chi2inv((1+c)/2, dof*N)/N).
//! @param samples N; not necessarily whole (an effective sample count of correlated samples)
//! @param confidence c, e.g. 0.95. @return (NaN, NaN) for samples <= 0.
std::pair<double, double> averageNeesBounds(double samples, std::size_t dof = 3, double confidence = 0.95);

}  // namespace ceiling_lamp_nav

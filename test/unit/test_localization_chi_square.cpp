// Chi-square quantiles against reference values (Boost.Math 1.74 / standard tables).
#include "ceiling_lamp_nav/localization/chi_square.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace ceiling_lamp_nav;

namespace
{
struct Reference
{
  double p, dof, quantile;
};
// Values of chi2inv(p, dof), 17 digits, computed with boost::math::quantile(chi_squared(dof), p).
const Reference kReferences[] = {
    {0.95, 1, 3.8414588206941245},       {0.975, 3, 9.3484036044961449},      {0.025, 3, 0.21579528262389788},
    {0.95, 2, 5.9914645471079799},       {0.99, 10, 23.209251158954356},      {0.05, 10, 3.94029913611906},
    {0.025, 300, 253.91232260248972},    {0.975, 300, 349.87446882991526},    {0.025, 3000, 2850.0849365197928},
    {0.975, 3000, 3153.7034935989818},   {0.5, 1, 0.45493642311957272},       {0.001, 1, 1.5707971492624902e-06},
    {0.025, 30000, 29521.805937252691},  {0.975, 30000, 30481.982656347922},  {0.5, 0.5, 0.087347604705746817},
    {0.999, 5, 20.515005652432876},      {0.025, 3e6, 2995200.9829102471},    {0.975, 3e6, 3004802.8057013326},
};
}  // namespace

TEST(ChiSquare, QuantileMatchesReferenceValues)
{
  for (const Reference& r : kReferences)
    EXPECT_NEAR(chiSquareQuantile(r.p, r.dof), r.quantile, 1e-9 * r.quantile) << "p=" << r.p << " dof=" << r.dof;
}

TEST(ChiSquare, CdfInvertsQuantile)
{
  for (double dof : {1.0, 2.0, 3.0, 7.5, 30.0, 300.0, 3000.0})
    for (double p : {0.001, 0.025, 0.3, 0.5, 0.9, 0.975, 0.999})
      EXPECT_NEAR(chiSquareCdf(chiSquareQuantile(p, dof), dof), p, 1e-11) << "p=" << p << " dof=" << dof;
}

TEST(ChiSquare, KnownCdfValues)
{
  // dof 2 is the exponential distribution: cdf = 1 - exp(-x/2).
  for (double x : {0.1, 1.0, 4.0, 20.0})
    EXPECT_NEAR(chiSquareCdf(x, 2.0), 1.0 - std::exp(-0.5 * x), 1e-14);
  // dof 1: cdf = erf(sqrt(x/2)).
  for (double x : {0.01, 1.0, 3.84, 12.0})
    EXPECT_NEAR(chiSquareCdf(x, 1.0), std::erf(std::sqrt(0.5 * x)), 1e-14);
  EXPECT_EQ(chiSquareCdf(-1.0, 3.0), 0.0);
}

TEST(ChiSquare, WilsonHilfertyIsCloseForLargeDof)
{
  for (const Reference& r : kReferences)
  {
    if (r.dof >= 300)
    {
      EXPECT_NEAR(chiSquareQuantileWilsonHilferty(r.p, r.dof), r.quantile, 1e-4 * r.quantile) << "dof=" << r.dof;
    }
  }
  // ... and poor for tiny dof, which is why the exact method is used there.
  EXPECT_GT(std::abs(chiSquareQuantileWilsonHilferty(0.001, 1.0) - 1.5707971492624902e-06), 0.5 * 1.5707971492624902e-06);
  EXPECT_GT(std::abs(chiSquareQuantileWilsonHilferty(0.025, 3.0) - 0.21579528262389788), 1e-3);
}

TEST(ChiSquare, NormalQuantile)
{
  EXPECT_NEAR(normalQuantile(0.975), 1.959963984540054, 1e-13);
  EXPECT_NEAR(normalQuantile(0.5), 0.0, 1e-15);
  EXPECT_NEAR(normalQuantile(1e-6), -4.753424308822899, 1e-11);
  EXPECT_TRUE(std::isnan(normalQuantile(0.0)));
  EXPECT_TRUE(std::isnan(normalQuantile(1.0)));
}

TEST(ChiSquare, AverageNeesBounds)
{
  // N = 1: the bounds of a single 3-DOF NEES are the chi2(3) quantiles.
  const auto b1 = averageNeesBounds(1, 3, 0.95);
  EXPECT_NEAR(b1.first, 0.21579528262389788, 1e-12);
  EXPECT_NEAR(b1.second, 9.3484036044961449, 1e-10);
  // N = 100: chi2inv(0.025/0.975, 300) / 100.
  const auto b100 = averageNeesBounds(100, 3, 0.95);
  EXPECT_NEAR(b100.first, 2.5391232260248972, 1e-10);
  EXPECT_NEAR(b100.second, 3.4987446882991526, 1e-10);
  // The bounds tighten around 3 as N grows.
  const auto b1e6 = averageNeesBounds(1000000, 3, 0.95);
  EXPECT_NEAR(b1e6.first, 2.9952009829102471, 1e-8);
  EXPECT_NEAR(b1e6.second, 3.0048028057013326, 1e-8);
  EXPECT_TRUE(std::isnan(averageNeesBounds(0).first));
}

TEST(ChiSquare, InvalidArgumentsGiveNaN)
{
  EXPECT_TRUE(std::isnan(chiSquareQuantile(0.0, 3.0)));
  EXPECT_TRUE(std::isnan(chiSquareQuantile(1.0, 3.0)));
  EXPECT_TRUE(std::isnan(chiSquareQuantile(0.5, 0.0)));
  EXPECT_TRUE(std::isnan(chiSquareQuantile(NAN, 3.0)));
  EXPECT_TRUE(std::isnan(regularizedGammaP(-1.0, 1.0)));
}

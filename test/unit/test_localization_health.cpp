// LocalizationHealth on its own: the evidence of each image and the state it gives.
#include "ceiling_lamp_nav/localization/localization_health.h"

#include <gtest/gtest.h>

using namespace ceiling_lamp_nav;

namespace
{
HealthEvidence image(double t, int used_full, int gate_failures = 0, double distance = 0.1, int expected = 1,
                     double sigma = 0.01)
{
  HealthEvidence e;
  e.t = t;
  e.dt = 0.1;
  e.distance = distance;
  e.expected = expected;
  e.used_full = used_full;
  e.gate_failures = gate_failures;
  e.position_sigma = sigma;
  return e;
}
}  // namespace

TEST(LocalizationHealth, GateFailuresDegradeThenLoseAndAMatchRecovers)
{
  LocalizationHealth h;  // degraded after 1, lost after 5 consecutive gate failures
  h.reset(0.0);
  EXPECT_FALSE(h.update(image(0.1, 1)));
  EXPECT_EQ(h.state(), LocalizationState::Ok);
  EXPECT_TRUE(h.reason().empty());
  for (int k = 1; k <= 4; ++k)
  {
    EXPECT_FALSE(h.update(image(0.1 + 0.1 * k, 0, 1)));
    EXPECT_EQ(h.state(), LocalizationState::Degraded) << k;
  }
  EXPECT_TRUE(h.update(image(0.6, 0, 1))) << "the fifth in a row enters LOST, once";
  EXPECT_EQ(h.state(), LocalizationState::Lost);
  EXPECT_EQ(h.reason(), "innovations too large: lamps in view failed the gate or were ambiguous in 5 consecutive images");
  EXPECT_FALSE(h.update(image(0.7, 0, 0))) << "LOST is sticky, not entered again";
  EXPECT_EQ(h.state(), LocalizationState::Lost);
  EXPECT_FALSE(h.update(image(0.8, 1)));
  EXPECT_EQ(h.state(), LocalizationState::Ok);
  EXPECT_EQ(h.lastMatchTime(), 0.8);
}

TEST(LocalizationHealth, DistanceAndTimeWithoutAMatchCountOnlyWhileLampsAreExpected)
{
  HealthParams p;
  p.degraded_distance = 1.0;
  p.lost_distance = 3.0;
  p.degraded_time = 100.0;
  LocalizationHealth h(p);
  h.reset(0.0);
  h.update(image(0.1, 0, 0, 5.0, 0));  // 5 m with no lamp expected in view: nothing wrong
  EXPECT_EQ(h.state(), LocalizationState::Ok);
  h.update(image(0.2, 0, 0, 1.5, 1));
  EXPECT_EQ(h.state(), LocalizationState::Degraded);
  EXPECT_EQ(h.reason(), "no lamp matched for 1.50 m while lamps were expected in view");
  EXPECT_TRUE(h.update(image(0.3, 0, 0, 1.5, 1)));
  EXPECT_EQ(h.reason(), "no lamp matched for 3.00 m while lamps were expected in view");
}

TEST(LocalizationHealth, UncertaintyAndPartialOnlyMatches)
{
  LocalizationHealth h;  // degraded_sigma 0.10 m, lost_sigma 0.60 m
  h.reset(0.0);
  h.update(image(0.1, 1, 0, 0.1, 1, 0.2));
  EXPECT_EQ(h.state(), LocalizationState::Degraded);
  EXPECT_EQ(h.reason(), "position uncertainty 0.20 m (1 sigma) exceeds degraded_sigma");
  HealthEvidence partial = image(0.2, 0);
  partial.used_partial = 1;
  h.update(partial);
  EXPECT_EQ(h.state(), LocalizationState::Degraded);
  EXPECT_EQ(h.reason(), "only partial lamps matched");
  EXPECT_TRUE(h.update(image(0.3, 1, 0, 0.1, 1, 0.7)));
  EXPECT_EQ(h.reason(), "position uncertainty 0.70 m (1 sigma) exceeds lost_sigma");
  h.reset(1.0);
  EXPECT_EQ(h.state(), LocalizationState::Ok);
  EXPECT_TRUE(h.reason().empty());
  EXPECT_EQ(h.lastMatchTime(), 1.0);
}

TEST(LocalizationHealth, StateNames)
{
  EXPECT_STREQ(toString(LocalizationState::Ok), "OK");
  EXPECT_STREQ(toString(LocalizationState::Degraded), "DEGRADED");
  EXPECT_STREQ(toString(LocalizationState::Lost), "LOST");
}

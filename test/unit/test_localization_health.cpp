// LocalizationHealth on its own: each transition of the state machine (doc/localization.md#health),
// its reason, and the hysteresis (separate enter / leave thresholds, evidence and dwell).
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

//! Feeds `n` images 0.1 s apart from `t` (returned: the next stamp).
double feed(LocalizationHealth& h, double t, int n, int used, int gate_failures = 0, double sigma = 0.01)
{
  for (int k = 0; k < n; ++k, t += 0.1)
    h.update(image(t, used, gate_failures, 0.05, 1, sigma));
  return t;
}
}  // namespace

TEST(LocalizationHealth, ASingleFailedGateChangesNothing)
{
  LocalizationHealth h;  // degraded after 3, lost after 10 consecutive gate failures
  h.reset(0.0);
  double t = feed(h, 0.1, 5, 1);
  for (int k = 0; k < 20; ++k)
  {
    // One image of gate failures between matches, again and again: never a change.
    EXPECT_FALSE(h.update(image(t, 0, 1)));
    t = feed(h, t + 0.1, 2, 1);
    EXPECT_EQ(h.state(), LocalizationState::Ok);
  }
  h.update(image(t, 0, 1));
  h.update(image(t + 0.1, 0, 1));
  EXPECT_EQ(h.state(), LocalizationState::Ok) << "two in a row are still no evidence";
  EXPECT_EQ(h.changes(), 0u);
}

TEST(LocalizationHealth, GateFailuresDegradeThenLoseWithTheirReasons)
{
  LocalizationHealth h;
  h.reset(0.0);
  double t = feed(h, 0.1, 3, 1);
  t = feed(h, t, 2, 0, 1);
  EXPECT_EQ(h.state(), LocalizationState::Ok);
  EXPECT_FALSE(h.update(image(t, 0, 1)));
  EXPECT_EQ(h.state(), LocalizationState::Degraded);
  EXPECT_EQ(h.reason(), "lamps in view failed the gate in 3 consecutive images");
  EXPECT_EQ(h.lastChange().from, LocalizationState::Ok);
  EXPECT_EQ(h.lastChange().to, LocalizationState::Degraded);
  t = feed(h, t + 0.1, 6, 0, 1);
  EXPECT_EQ(h.state(), LocalizationState::Degraded);
  EXPECT_TRUE(h.update(image(t, 0, 1))) << "the tenth in a row enters LOST, once";
  EXPECT_EQ(h.state(), LocalizationState::Lost);
  EXPECT_EQ(h.reason(), "innovations too large: lamps in view failed the gate in 10 consecutive images");
  EXPECT_EQ(h.lastChange().reason, h.reason());
  EXPECT_FALSE(h.update(image(t + 0.1, 0, 1))) << "LOST is not entered again";
  EXPECT_EQ(h.changes(), 2u);
}

//! One image whose usable lamps failed the gate `offset` m from the nearest map lamp.
HealthEvidence failed(double t, double offset, int ambiguous = 0)
{
  HealthEvidence e = image(t, 0, 1);
  e.gate_offset = offset;
  e.ambiguous = ambiguous;
  return e;
}

TEST(LocalizationHealth, LampsThatFailTheGateByLittleAreNoContradiction)
{
  HealthParams p;  // gate_min_offset 0.03 m, degraded after 3, lost after 10
  LocalizationHealth h(p);
  h.reset(0.0);
  double t = feed(h, 0.1, 3, 1);
  // 2 cm off with a covariance of 1 mm: the covariance is too small, the pose is not wrong.
  for (int k = 0; k < p.lost_gate_failures - 1; ++k, t += 0.1)
    h.update(failed(t, 0.02));
  EXPECT_EQ(h.state(), LocalizationState::Ok);
  EXPECT_EQ(h.changes(), 0u);
  // Not confirmed for lost_gate_failures images: DEGRADED, never LOST on that alone.
  EXPECT_FALSE(h.update(failed(t, 0.02)));
  EXPECT_EQ(h.state(), LocalizationState::Degraded);
  EXPECT_EQ(h.reason(),
            "lamps in view failed the gate by less than 0.03 m or were ambiguous in 10 consecutive images: the pose is "
            "not confirmed");
  for (int k = 0; k < 30; ++k)
    EXPECT_FALSE(h.update(failed(t += 0.1, 0.02)));
  EXPECT_EQ(h.state(), LocalizationState::Degraded);
  EXPECT_EQ(h.changes(), 1u);
}

TEST(LocalizationHealth, LampsFarFromTheMapContradictThePose)
{
  LocalizationHealth h;
  h.reset(0.0);
  double t = feed(h, 0.1, 3, 1);
  h.update(failed(t, 0.45));
  h.update(failed(t + 0.1, 0.40));
  EXPECT_EQ(h.state(), LocalizationState::Ok) << "two in a row are still no evidence";
  h.update(failed(t + 0.2, 0.50));
  EXPECT_EQ(h.state(), LocalizationState::Degraded);
  EXPECT_EQ(h.reason(), "lamps in view failed the gate by at least 0.40 m in 3 consecutive images");
  t += 0.3;
  for (int k = 0; k < 6; ++k, t += 0.1)
    EXPECT_FALSE(h.update(failed(t, 0.45)));
  EXPECT_TRUE(h.update(failed(t, 0.45)));
  EXPECT_EQ(h.reason(), "innovations too large: lamps in view failed the gate by at least 0.40 m in 10 consecutive images");
  // Just above the bound counts too: a pose 4 cm off with a 1 mm sigma is lost, however close.
  LocalizationHealth g;
  g.reset(0.0);
  for (int k = 0; k < 10; ++k)
    g.update(failed(0.1 * (k + 1), 0.031));
  EXPECT_EQ(g.state(), LocalizationState::Lost);
}

TEST(LocalizationHealth, ALampThatAgreesEndsAContradiction)
{
  LocalizationHealth h;
  h.reset(0.0);
  double t = feed(h, 0.1, 3, 1);
  for (int k = 0; k < 3; ++k)
  {
    // Two images far off, then one whose failed lamp lies close to a map lamp (or is ambiguous:
    // two map lamps explain it): never three contradictions in a row (nine images unconfirmed,
    // below lost_gate_failures).
    h.update(failed(t, 0.5));
    h.update(failed(t + 0.1, 0.5));
    h.update(k % 2 ? failed(t + 0.2, 0.01) : failed(t + 0.2, 0.5, 1));
    t += 0.3;
    EXPECT_EQ(h.state(), LocalizationState::Ok) << k;
  }
  t = feed(h, t, 1, 1);  // a match resets both counts
  h.update(failed(t, 0.5));
  h.update(failed(t + 0.1, 0.5));
  EXPECT_EQ(h.state(), LocalizationState::Ok);
  EXPECT_EQ(h.changes(), 0u);
  // Ambiguous lamps alone, image after image: not confirmed, so DEGRADED after lost_gate_failures.
  HealthEvidence amb = image(t, 0);
  amb.ambiguous = 1;
  LocalizationHealth g;
  g.reset(0.0);
  for (int k = 0; k < 9; ++k)
    g.update(amb);
  EXPECT_EQ(g.state(), LocalizationState::Ok);
  g.update(amb);
  EXPECT_EQ(g.state(), LocalizationState::Degraded);
}

TEST(LocalizationHealth, LostLeavesOnlyThroughDegradedWithEvidenceAndDwell)
{
  HealthParams p;
  p.min_dwell = 1.0;
  p.recover_images = 3;
  LocalizationHealth h(p);
  h.reset(0.0);
  double t = feed(h, 0.1, 10, 0, 1);
  ASSERT_EQ(h.state(), LocalizationState::Lost);
  const double lost_at = h.lastChange().t;
  t = feed(h, t, 5, 0, 0);  // nothing matched: stays LOST
  EXPECT_EQ(h.state(), LocalizationState::Lost);
  h.update(image(t, 1));  // re-acquired
  EXPECT_EQ(h.state(), LocalizationState::Degraded);
  EXPECT_EQ(h.lastChange().from, LocalizationState::Lost);
  EXPECT_NE(h.reason().find("re-acquired"), std::string::npos) << h.reason();
  const double reacquired_at = t;
  EXPECT_GT(reacquired_at - lost_at, 0.0);
  // Matches in every image: OK only after min_dwell in DEGRADED (recover_images is met earlier).
  t += 0.1;
  while (h.state() == LocalizationState::Degraded && t < reacquired_at + 5.0)
  {
    h.update(image(t, 1));
    t += 0.1;
  }
  EXPECT_EQ(h.state(), LocalizationState::Ok);
  EXPECT_GE(h.lastChange().t - reacquired_at, 1.0 - 1e-9);
  EXPECT_LT(h.lastChange().t - reacquired_at, 1.2);
  EXPECT_NE(h.lastChange().reason.find("recovered"), std::string::npos) << h.lastChange().reason;
  EXPECT_TRUE(h.reason().empty());
  EXPECT_EQ(h.changes(), 4u);  // OK -> DEGRADED -> LOST -> DEGRADED -> OK
}

TEST(LocalizationHealth, RecoveryNeedsConsecutiveMatches)
{
  HealthParams p;
  p.min_dwell = 0.0;
  p.recover_images = 3;
  LocalizationHealth h(p);
  h.reset(0.0);
  double t = feed(h, 0.1, 3, 0, 1);
  ASSERT_EQ(h.state(), LocalizationState::Degraded);
  // Matches interrupted by gate failures before three in a row: still DEGRADED.
  for (int k = 0; k < 5; ++k)
  {
    t = feed(h, t, 2, 1);
    h.update(image(t, 0, 1));
    t += 0.1;
    EXPECT_EQ(h.state(), LocalizationState::Degraded) << k;
  }
  t = feed(h, t, 3, 1);
  EXPECT_EQ(h.state(), LocalizationState::Ok);
}

TEST(LocalizationHealth, UncertaintyHasSeparateEnterAndLeaveThresholds)
{
  HealthParams p;  // degraded_sigma 0.10, recover_sigma 0.07, lost_sigma 0.60
  p.min_dwell = 0.0;
  LocalizationHealth h(p);
  h.reset(0.0);
  double t = feed(h, 0.1, 3, 1, 0, 0.09);
  EXPECT_EQ(h.state(), LocalizationState::Ok);
  h.update(image(t, 1, 0, 0.1, 1, 0.11));
  EXPECT_EQ(h.state(), LocalizationState::Degraded);
  EXPECT_EQ(h.reason(), "position uncertainty 0.11 m (1 sigma) exceeds degraded_sigma");
  // Back below the enter threshold but above the leave one: stays DEGRADED however long.
  t = feed(h, t + 0.1, 30, 1, 0, 0.08);
  EXPECT_EQ(h.state(), LocalizationState::Degraded);
  t = feed(h, t, 3, 1, 0, 0.06);
  EXPECT_EQ(h.state(), LocalizationState::Ok);
  EXPECT_TRUE(h.update(image(t, 1, 0, 0.1, 1, 0.7)));
  EXPECT_EQ(h.reason(), "position uncertainty 0.70 m (1 sigma) exceeds lost_sigma");
  EXPECT_EQ(h.changes(), 3u);
  h.reset(1.0);
  EXPECT_EQ(h.state(), LocalizationState::Ok);
  EXPECT_TRUE(h.reason().empty());
  EXPECT_EQ(h.lastMatchTime(), 1.0);
}

TEST(LocalizationHealth, StretchesBetweenLampsAreOkAndOnlyExpectedUnseenLampsCount)
{
  HealthParams p;  // degraded_distance 3 m, lost_distance 8 m
  LocalizationHealth h(p);
  h.reset(0.0);
  h.update(image(0.1, 0, 0, 6.0, 0));  // 6 m with no lamp expected in view: an ordinary stretch
  EXPECT_EQ(h.state(), LocalizationState::Ok);
  h.update(image(0.2, 0, 0, 2.5, 1));  // a dark lamp: 2.5 m with it expected, not seen
  EXPECT_EQ(h.state(), LocalizationState::Ok);
  h.update(image(0.3, 0, 0, 1.0, 1));
  EXPECT_EQ(h.state(), LocalizationState::Degraded);
  EXPECT_EQ(h.reason(), "no lamp matched for 3.50 m while lamps were expected in view");
  EXPECT_TRUE(h.update(image(0.4, 0, 0, 4.5, 1)));
  EXPECT_EQ(h.reason(), "no lamp matched for 8.00 m while lamps were expected in view");
}

TEST(LocalizationHealth, PartialLampsThatCorrectThePoseAreNoReasonToDegrade)
{
  LocalizationHealth h;
  h.reset(0.0);
  HealthEvidence partial = image(0.1, 0);
  partial.used_partial = 1;
  h.update(partial);
  EXPECT_EQ(h.state(), LocalizationState::Ok);
  EXPECT_EQ(h.lastMatchTime(), 0.1);
}

TEST(LocalizationHealth, StateNames)
{
  EXPECT_STREQ(toString(LocalizationState::Ok), "OK");
  EXPECT_STREQ(toString(LocalizationState::Degraded), "DEGRADED");
  EXPECT_STREQ(toString(LocalizationState::Lost), "LOST");
}

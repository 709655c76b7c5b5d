// ErrorBudget: the error covariance of a filter whose noise model is off by a factor per source,
// carried through the filter's own gains, with the factors fitted to its innovations.
#include "ceiling_lamp_nav/localization/error_budget.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include <random>

using namespace ceiling_lamp_nav;

namespace
{
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

//! A linear 6-state system (a pose and three slowly wandering extra states) measured in its first
//! three states, and a Kalman filter that assumes the unit noise Q, R while the truth has q Q and
//! r R. Runs `steps` updates; returns the average NEES of the filter's own covariance and of the
//! budget's, the budget fitted as it goes (samples after the first `burn_in` updates).
struct BudgetRun
{
  double nees_filter = 0.0, nees_budget = 0.0;
  double theta_process = 0.0, theta_white = 0.0;
};

BudgetRun simulate(double q_true, double r_true, int steps, int burn_in, unsigned seed)
{
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01;
  Mat6 F = Mat6::Identity();
  F(0, 2) = 0.05;
  F(1, 2) = -0.03;
  F(0, 3) = 0.1;
  F(2, 4) = 0.02;
  Mat6 Q = Mat6::Zero();
  Q.diagonal() << 4e-4, 1e-4, 2e-4, 1e-6, 1e-6, 1e-6;
  Eigen::Matrix3d R;
  R << 1e-4, 2e-5, 0, 2e-5, 2e-4, 0, 0, 0, 5e-5;
  Eigen::Matrix<double, 3, 6> H = Eigen::Matrix<double, 3, 6>::Zero();
  H.leftCols<3>().setIdentity();
  const Eigen::Matrix3d Hi = Eigen::Matrix3d::Identity();
  const Mat6 Lq = (q_true * Q + 1e-12 * Mat6::Identity()).llt().matrixL();
  const Eigen::Matrix3d Lr = (r_true * R).llt().matrixL();

  Vec6 x = Vec6::Zero(), xh = Vec6::Zero();  // truth and estimate
  Mat6 P = 1e-4 * Mat6::Identity();
  for (int i = 0; i < 6; ++i)
    x(i) = 1e-2 * n01(rng);
  ErrorBudget budget;
  budget.reset(Eigen::MatrixXd(P));
  BudgetRun run;
  int counted = 0;
  for (int k = 0; k < steps; ++k)
  {
    Vec6 w;
    for (int i = 0; i < 6; ++i)
      w(i) = n01(rng);
    x = F * x + Lq * w;
    xh = F * xh;
    P = F * P * F.transpose() + Q;
    budget.predict(F, Q);
    Eigen::Vector3d v(n01(rng), n01(rng), n01(rng));
    const Eigen::Vector3d z = H * x + Lr * v;
    const Eigen::Vector3d nu = z - H * xh;
    const Eigen::Matrix3d S = H * P * H.transpose() + R;
    budget.addInnovation(nu, S, 3, Hi, -1, R, Eigen::Matrix3d::Zero());
    // The update in the budget's terms: G = Hᵀ W H, X = (I + P G)⁻¹ P, Mw = Hᵀ W R W H.
    const Eigen::Matrix3d W = R.inverse();
    const Mat6 G = H.transpose() * W * H;
    const Mat6 X = (Mat6::Identity() + P * G).lu().solve(P);
    const Mat6 Mw = H.transpose() * W * R * W * H;
    xh += X * H.transpose() * W * nu;
    P = X;
    budget.update(Eigen::MatrixXd(X), Eigen::MatrixXd(G), Eigen::MatrixXd(Mw), Eigen::MatrixXd::Zero(6, 6));
    if (k < burn_in)
      continue;
    const Eigen::Vector3d e = (x - xh).head<3>();
    run.nees_filter += e.dot(P.topLeftCorner<3, 3>().ldlt().solve(e));
    const Eigen::Matrix3d Cb = budget.covariance().topLeftCorner<3, 3>();
    run.nees_budget += e.dot(Cb.ldlt().solve(e));
    ++counted;
  }
  run.nees_filter /= counted;
  run.nees_budget /= counted;
  run.theta_process = budget.scale(ErrorBudget::Process);
  run.theta_white = budget.scale(ErrorBudget::White);
  return run;
}
}  // namespace

// With the noise as the filter assumes it, the budget is the filter's own covariance.
TEST(ErrorBudget, MatchedNoiseGivesTheFiltersCovariance)
{
  const BudgetRun r = simulate(1.0, 1.0, 3000, 200, 1);
  EXPECT_NEAR(r.theta_process, 1.0, 0.2);
  EXPECT_NEAR(r.theta_white, 1.0, 0.2);
  EXPECT_NEAR(r.nees_filter, 3.0, 0.4);
  EXPECT_NEAR(r.nees_budget, 3.0, 0.4);
}

namespace
{
//! The budget's fit and NEES on a run whose noise is (q, r) times what the filter assumes.
BudgetRun expectHonest(double q, double r, unsigned seed)
{
  const BudgetRun run = simulate(q, r, 3000, 500, seed);
  std::printf("process x%.2f, white x%.2f: filter NEES %.2f, budget NEES %.2f, fitted process %.2f, white %.2f\n", q,
              r, run.nees_filter, run.nees_budget, run.theta_process, run.theta_white);
  EXPECT_NEAR(run.theta_process, q, 0.2 * q);
  EXPECT_NEAR(run.theta_white, r, 0.5 * r);
  EXPECT_NEAR(run.nees_budget, 3.0, 0.5);
  return run;
}
}  // namespace

// Process noise 4x what the filter assumes: its covariance is overconfident; the budget learns
// the factor from the innovations and its covariance is honest.
TEST(ErrorBudget, LearnsAProcessNoiseTooSmallAndPublishesAnHonestCovariance)
{
  EXPECT_GT(expectHonest(4.0, 1.0, 5).nees_filter, 4.0);
}

// Both noises a quarter of what the filter assumes: its covariance is underconfident; the budget
// learns both factors (the matrix of the innovations, not only its trace, separates them).
TEST(ErrorBudget, LearnsNoiseTooLargeAndPublishesAnHonestCovariance)
{
  EXPECT_LT(expectHonest(0.25, 0.25, 6).nees_filter, 1.5);
}

// The bias slots: appending, decaying and removing keep every piece the state's size, and a
// bias slot's variance follows its Gauss-Markov decay toward B.
TEST(ErrorBudget, BiasSlotsFollowTheStatesSize)
{
  ErrorBudget budget;
  budget.reset(Eigen::MatrixXd(1e-4 * Mat6::Identity()));
  const Eigen::Matrix3d B = 4e-6 * Eigen::Matrix3d::Identity();
  budget.appendSlot(B);
  budget.appendSlot(2.0 * B);
  ASSERT_EQ(budget.dimension(), 12);
  EXPECT_DOUBLE_EQ(budget.covariance()(6, 6), 4e-6);
  EXPECT_DOUBLE_EQ(budget.covariance()(9, 9), 8e-6);
  budget.decaySlot(1, 0.5, 2.0 * B);  // 0.25 * 8e-6 + 0.75 * 8e-6
  EXPECT_NEAR(budget.covariance()(9, 9), 8e-6, 1e-18);
  budget.removeSlot(0);
  ASSERT_EQ(budget.dimension(), 9);
  EXPECT_NEAR(budget.covariance()(6, 6), 8e-6, 1e-18);
  budget.decaySlot(5, 0.5, B);  // no such slot: ignored
  EXPECT_EQ(budget.dimension(), 9);
}

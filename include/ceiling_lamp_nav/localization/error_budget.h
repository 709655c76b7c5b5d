#pragma once
//! @file error_budget.h
//! @brief The covariance of the error the filter actually makes, split by the noise source it
//! came from, with each source's true size learnt from the innovations (ROS-free).
//!
//! The filter's covariance is what its configured noise says; on a robot, lens or lamp look the
//! noise was not fitted to, it is wrong by a factor per source (doc/localization.md#error-budget).
//! For a (linearised) filter with the gains it used, the error covariance is linear in the true
//! noise sizes: P_true = A_0 + sum_s theta_s A_s, where A_s is the covariance that source s at
//! its configured size leaves in the state, carried through the same predictions and updates
//! (the same gains) as the filter's own, and A_0 what is left of the prior. The sources are the
//! odometry process noise, the lamps' persisting bias (the lamp bias states' B) and the lamps'
//! white noise. Every lamp's innovation nu then tests them: whitened by any S = L Lᵀ,
//! E[L⁻¹ nu nuᵀ L⁻ᵀ] = L⁻¹ (H A_0 Hᵀ + sum_s theta_s (H A_s Hᵀ + R_s)) L⁻ᵀ, so a least-squares fit
//! of theta to every entry of the whitened nu nuᵀ over the lamps (forgetting, ridged toward the
//! configured size) estimates the sizes, and A_0 + sum theta_s A_s is the covariance to publish.
//! It does not change the estimate: the filter keeps its own gains.
//!
//! The pieces span the filter's whole state: 6 pose and odometry-bias states, then 3 per lamp bias
//! state (LampBiasStates, whose slot operations call decaySlot / appendSlot / removeSlot).

#include <Eigen/Core>

#include <array>

namespace ceiling_lamp_nav
{

class ErrorBudget
{
public:
  enum Source : int
  {
    Process = 0,  //!< odometry noise (and the odometry bias random walk)
    Bias = 1,     //!< the lamps' persisting error (bias states, or B counted as white without one)
    White = 2,    //!< the lamps' white noise (detector sigma, map and mount terms)
  };
  static constexpr int kSources = 3;

  struct Params
  {
    double window = 1000.0;       //!< (lamps) forgetting window of the fit
    double prior_weight = 1.0;    //!< (lamps) ridge toward the configured sizes (theta = 1)
    double min_scale = 0.01;      //!< smallest theta
    double max_scale = 400.0;     //!< largest theta
    double min_lamps = 20.0;      //!< lamps of evidence before the fit is used
  };

  void setParams(const Params& p) { p_ = p; }

  //! @brief Everything forgotten (a new run): no pieces, sizes back to 1.
  void clear();
  //! @brief The state's covariance restarts at P (the whole state): all of it is prior.
  //! The learnt sizes are kept (they belong to the robot and the camera, not to the pose).
  void reset(const Eigen::MatrixXd& P);
  bool active() const { return prior_.rows() > 0; }
  int dimension() const { return static_cast<int>(prior_.rows()); }

  //! @brief Prediction over the pose / odometry-bias states: x <- F x + w, cov(w) = Q_unit
  //! (the odometry noise at its configured size).
  void predict(const Eigen::Matrix<double, 6, 6>& F, const Eigen::Matrix<double, 6, 6>& Q_unit);
  //! @brief Lamp bias slot k moved (b <- rho b + sqrt(1 - rho^2) w, cov(w) = B_unit).
  void decaySlot(int k, double rho, const Eigen::Matrix3d& B_unit);
  //! @brief A new lamp bias slot at the end: b ~ B_unit.
  void appendSlot(const Eigen::Matrix3d& B_unit);
  //! @brief Slot k marginalised out.
  void removeSlot(int k);

  //! @brief One lamp's innovation at the prediction: nu (m rows used), the filter's S block for
  //! it, its Jacobian Hi over (x, y, yaw), its bias columns c (-1: no bias state), its white
  //! noise at the configured size R_unit and the bias counted as white (no state) B_unit.
  void addInnovation(const Eigen::Vector3d& nu, const Eigen::Matrix3d& S, int m, const Eigen::Matrix3d& Hi, int c,
                     const Eigen::Matrix3d& R_unit, const Eigen::Matrix3d& B_unit);
  //! @brief The filter's update with posterior X and G = H' W H (W = the filter's R^-1), Mw and
  //! Mb = H' W R W H with R the white noise and the bias counted as white, at configured size.
  void update(const Eigen::MatrixXd& X, const Eigen::MatrixXd& G, const Eigen::MatrixXd& Mw,
              const Eigen::MatrixXd& Mb);

  //! @brief Whether enough lamps were seen for the fitted sizes to be used.
  bool ready() const { return active() && n_ >= p_.min_lamps; }
  //! @brief A_0 + sum theta_s A_s over the whole state.
  Eigen::MatrixXd covariance() const;
  //! @brief Its pose block propagated by F with the process noise Q_unit (between images).
  Eigen::Matrix3d predictedPoseCovariance(const Eigen::Matrix<double, 6, 6>& F,
                                          const Eigen::Matrix<double, 6, 6>& Q_unit) const;
  double scale(Source s) const { return theta_[s]; }

private:
  void solve();

  Params p_;
  Eigen::MatrixXd prior_;
  std::array<Eigen::MatrixXd, kSources> piece_;
  Eigen::Matrix3d xx_ = Eigen::Matrix3d::Zero();  // forgetting sums of the fit: sum x xᵀ, x y
  Eigen::Vector3d xy_ = Eigen::Vector3d::Zero();
  double n_ = 0.0;
  Eigen::Vector3d theta_ = Eigen::Vector3d::Ones();
};

}  // namespace ceiling_lamp_nav

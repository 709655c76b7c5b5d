#pragma once
//! @file lamp_bias_states.h
//! @brief The correlated part of the lamp measurement errors as filter states (ROS-free).
//!
//! A lamp's measured centre and axis carry an error that persists over the images it is seen in
//! (detector bias from vignetting, halo, blur and lens residuals: it depends on where the lamp is
//! in the image), so fusing every image as independent counts the same error many times and the
//! covariance shrinks far below the error (doc/localization.md#correlated-lamp-errors). Each lamp
//! being tracked gets a bias b (x, y, axis in base_link, the measurement's own space) in the
//! state: z = h(pose) + b + white noise. b is a first-order Gauss-Markov process in the lamp's
//! image displacement: between two uses whose lamp ends moved d pixels apart (the centre's shift
//! plus the half length times the axis's turn: the error depends on the lamp's place and its
//! orientation in the image, so turning in place under a lamp is no free average), b <- rho b
//! with rho = exp(-d / L) and its variance tends to B (the lamp's measurement bias covariance, LampInBase::bias_covariance). A
//! lamp first seen has b = 0 with covariance B; a lamp that has left the view for longer than the
//! timeout is marginalised out (its rows dropped), which is exact. At most `capacity` lamps have
//! a state; a lamp beyond that counts its bias as white noise in every image (B added to R).
//!
//! The states live beside the 6-state pose filter: `cross` is cov(pose state, b) (6 x 3n),
//! `cov` is cov(b) (3n x 3n), in slot order.

#include "ceiling_lamp_nav/localization/error_budget.h"

#include <Eigen/Core>

#include <vector>

namespace ceiling_lamp_nav
{

//! @brief H M Hᵀ of one lamp's measurement over a covariance M of the augmented state (6 pose and
//! odometry-bias states, then 3 per lamp bias): Hi over (x, y, yaw) and, when the lamp has a bias
//! state at columns c (c >= 0), the identity over it.
Eigen::Matrix3d lampCovarianceBlock(const Eigen::Matrix3d& Hi, const Eigen::MatrixXd& M, int c);

class LampBiasStates
{
public:
  //! One lamp's entry: the map lamp, where it was last seen in the image (centre, px; axis, rad)
  //! and when (s).
  struct Slot
  {
    int lamp = -1;
    double u = 0.0, v = 0.0, theta = 0.0, t = 0.0;
  };
  //! One lamp used in an update: map lamp, image centre (px), axis (rad) and half its length
  //! (px), bias covariance B (3 x 3) the filter uses and its configured size B_unit (ErrorBudget).
  struct Use
  {
    int lamp = -1;
    double u = 0.0, v = 0.0, theta = 0.0, half_length = 0.0;
    Eigen::Matrix3d B = Eigen::Matrix3d::Zero();
    Eigen::Matrix3d B_unit = Eigen::Matrix3d::Zero();
  };

  void clear();
  bool empty() const { return slots_.empty(); }
  int size() const { return static_cast<int>(slots_.size()); }
  const std::vector<Slot>& slots() const { return slots_; }

  //! @brief Before an update at time t: drops the lamps unseen for longer than `timeout` (s),
  //! moves each used lamp's bias to its new image position (Gauss-Markov, correlation length
  //! `length` px) or gives it a new state (evicting the longest unseen lamp not used now when
  //! `capacity` lamps already have one), and returns per use its slot (-1: no state, count its
  //! bias as white). `cross` is the pose-state cross covariance, already propagated to t;
  //! `budget` (optional) gets the same slot operations.
  std::vector<int> prepare(double t, const std::vector<Use>& uses, double length, int capacity, double timeout,
                           Eigen::MatrixXd* cross, ErrorBudget* budget = nullptr);

  //! Bias estimates (3 per slot), their covariance and their cross covariance with the pose state.
  Eigen::VectorXd b;
  Eigen::MatrixXd cov;
  Eigen::MatrixXd cross;  //!< 6 x 3n, at the state's stamp (the caller keeps it with the pose state)

private:
  int find(int lamp) const;
  //! Marginalises slot k out (its rows and columns removed from b, cov and cross).
  void remove(int k, Eigen::MatrixXd* cross, ErrorBudget* budget);
  void append(const Use& u, double t, Eigen::MatrixXd* cross, ErrorBudget* budget);

  std::vector<Slot> slots_;
};

}  // namespace ceiling_lamp_nav

#include "ceiling_lamp_nav/localization/lamp_bias_states.h"

#include <algorithm>
#include <cmath>

namespace ceiling_lamp_nav
{

namespace
{
//! Removes rows [r, r + n) of a matrix (keeps the others in order).
void removeRows(Eigen::MatrixXd* m, int r, int n)
{
  const int tail = static_cast<int>(m->rows()) - r - n;
  if (tail > 0)
    m->middleRows(r, tail) = m->bottomRows(tail).eval();
  m->conservativeResize(m->rows() - n, Eigen::NoChange);
}

void removeCols(Eigen::MatrixXd* m, int c, int n)
{
  const int tail = static_cast<int>(m->cols()) - c - n;
  if (tail > 0)
    m->middleCols(c, tail) = m->rightCols(tail).eval();
  m->conservativeResize(Eigen::NoChange, m->cols() - n);
}
}  // namespace

Eigen::Matrix3d lampCovarianceBlock(const Eigen::Matrix3d& Hi, const Eigen::MatrixXd& M, int c)
{
  Eigen::Matrix3d B = Hi * M.topLeftCorner<3, 3>() * Hi.transpose();
  if (c >= 0)
  {
    const Eigen::Matrix3d HC = Hi * M.block<3, 3>(0, c);
    B += HC + HC.transpose() + M.block<3, 3>(c, c);
  }
  return B;
}

void LampBiasStates::clear()
{
  slots_.clear();
  b.resize(0);
  cov.resize(0, 0);
  cross.resize(6, 0);
}

int LampBiasStates::find(int lamp) const
{
  for (std::size_t k = 0; k < slots_.size(); ++k)
    if (slots_[k].lamp == lamp)
      return static_cast<int>(k);
  return -1;
}

void LampBiasStates::remove(int k, Eigen::MatrixXd* cross_now, ErrorBudget* budget)
{
  if (budget)
    budget->removeSlot(k);
  const int r = 3 * k;
  const int tail = static_cast<int>(b.size()) - r - 3;
  if (tail > 0)
    b.segment(r, tail) = b.tail(tail).eval();
  b.conservativeResize(b.size() - 3);
  removeRows(&cov, r, 3);
  removeCols(&cov, r, 3);
  removeCols(cross_now, r, 3);
  slots_.erase(slots_.begin() + k);
}

void LampBiasStates::append(const Use& u, double t, Eigen::MatrixXd* cross_now, ErrorBudget* budget)
{
  if (budget)
    budget->appendSlot(u.B_unit);
  const int n = static_cast<int>(b.size());
  b.conservativeResize(n + 3);
  b.tail<3>().setZero();
  cov.conservativeResize(n + 3, n + 3);
  cov.rightCols<3>().setZero();
  cov.bottomRows<3>().setZero();
  cov.bottomRightCorner<3, 3>() = u.B;
  cross_now->conservativeResize(6, n + 3);
  cross_now->rightCols<3>().setZero();
  slots_.push_back({ u.lamp, u.u, u.v, u.theta, t });
}

std::vector<int> LampBiasStates::prepare(double t, const std::vector<Use>& uses, double length, int capacity,
                                         double timeout, Eigen::MatrixXd* cross_now, ErrorBudget* budget)
{
  if (cross_now->rows() != 6 || cross_now->cols() != b.size())
    cross_now->setZero(6, b.size());
  for (int k = size() - 1; k >= 0; --k)
    if (t - slots_[k].t > timeout || capacity <= 0)
      remove(k, cross_now, budget);
  std::vector<char> used_now(slots_.size(), 0);
  // The lamps with a state: their bias moves with the lamp in the image.
  for (const Use& u : uses)
  {
    const int k = find(u.lamp);
    if (k < 0)
      continue;
    used_now[k] = 1;
    Slot& s = slots_[k];
    const double turn = std::abs(std::remainder(u.theta - s.theta, M_PI));  // axes are lines
    const double d = std::hypot(u.u - s.u, u.v - s.v) + u.half_length * turn;
    const double rho = length > 0.0 ? std::exp(-d / length) : 0.0;
    const int r = 3 * k;
    b.segment<3>(r) *= rho;
    cov.middleRows<3>(r) *= rho;
    cov.middleCols<3>(r) *= rho;
    cov.block<3, 3>(r, r) += (1.0 - rho * rho) * u.B;
    cross_now->middleCols<3>(r) *= rho;
    if (budget)
      budget->decaySlot(k, rho, u.B_unit);
    s.u = u.u;
    s.v = u.v;
    s.theta = u.theta;
    s.t = t;
  }
  // New lamps: a state each while there is room (or a lamp not used now to make room for).
  for (const Use& u : uses)
  {
    if (find(u.lamp) >= 0 || capacity <= 0)
      continue;
    if (size() >= capacity)
    {
      int oldest = -1;
      for (int k = 0; k < size(); ++k)
        if (!used_now[k] && (oldest < 0 || slots_[k].t < slots_[oldest].t))
          oldest = k;
      if (oldest < 0)
        continue;  // every state is in use in this image: this lamp's bias counts as white
      remove(oldest, cross_now, budget);
      used_now.erase(used_now.begin() + oldest);
    }
    append(u, t, cross_now, budget);
    used_now.push_back(1);
  }
  std::vector<int> slot_of(uses.size(), -1);
  for (std::size_t i = 0; i < uses.size(); ++i)
    slot_of[i] = find(uses[i].lamp);
  return slot_of;
}

}  // namespace ceiling_lamp_nav

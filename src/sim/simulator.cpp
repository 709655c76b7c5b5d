#include "ceiling_lamp_nav/sim/simulator.h"

#include <algorithm>
#include <cmath>

namespace ceiling_lamp_nav
{

namespace
{
uint32_t derivedSeed(uint32_t seed, uint32_t stream)
{
  std::seed_seq s{ seed, 0xba5eu, stream };
  uint32_t out = 0;
  s.generate(&out, &out + 1);
  return out;
}
}  // namespace

Simulator::Simulator(const Scenario& scenario)
  : scenario_(scenario)
  , base_(scenario.base)
  , follower_(scenario.path, scenario.follower)
  , camera_(scenario.camera, derivedSeed(scenario.seed, 1))
  , slip_rng_(derivedSeed(scenario.seed, 2))
{
  t_ = scenario_.start_time;
  base_.reset(scenario_.start);
  camera_.start(t_);
  next_encoder_ = t_;
  last_sample_t_ = t_;
  switch_done_.assign(scenario_.switches.size(), false);
  applySwitches();
}

double Simulator::endTime() const
{
  if (scenario_.duration > 0.0)
    return scenario_.start_time + scenario_.duration;
  const double cap = scenario_.start_time + scenario_.max_duration;
  if (!scripted_ || path_done_time_ < 0.0)
    return cap;
  return std::min(cap, path_done_time_ + scenario_.tail);
}

void Simulator::setCommand(double v, double w)
{
  command_.v = v;
  command_.w = w;
}

void Simulator::applySwitches()
{
  for (size_t i = 0; i < scenario_.switches.size(); ++i)
  {
    if (switch_done_[i])
      continue;
    const ModeSwitch& s = scenario_.switches[i];
    const bool due = (s.at_time >= 0.0 && t_ >= scenario_.start_time + s.at_time - 1e-9) ||
                     (s.at_segment >= 0 && scripted_ && static_cast<int>(follower_.currentSegment()) >= s.at_segment);
    if (due)
    {
      camera_.setMode(s.mode, t_);
      switch_done_[i] = true;
    }
  }
}

void Simulator::advanceTo(double t)
{
  const double dt_max = scenario_.physics_dt;
  while (t_ < t - 1e-12)
  {
    const double dt = std::min(dt_max, t - t_);
    BaseCommand cmd = command_;
    if (scripted_)
      cmd = follower_.update(t_, base_.pose());
    base_.step(dt, cmd.v, cmd.w, slip_rng_);
    t_ += dt;
    if (scripted_ && follower_.done() && path_done_time_ < 0.0)
      path_done_time_ = t_;
    applySwitches();
  }
}

EncoderSample Simulator::sampleEncoders()
{
  EncoderSample s;
  s.t = t_;
  s.left = base_.encoderLeft();
  s.right = base_.encoderRight();
  const double dt = t_ - last_sample_t_;
  if (dt > 0.0)
  {
    s.left_rate = (base_.wheelAngleLeft() - last_left_) / dt;
    s.right_rate = (base_.wheelAngleRight() - last_right_) / dt;
  }
  last_left_ = base_.wheelAngleLeft();
  last_right_ = base_.wheelAngleRight();
  last_sample_t_ = t_;
  s.truth = base_.pose();
  s.v = base_.linearVelocity();
  s.w = base_.angularVelocity();
  // Scheduled on a fixed grid from the start so the rate does not drift with rounding.
  const double period = 1.0 / scenario_.encoder_rate;
  const double k = std::floor((t_ - scenario_.start_time) / period + 1e-6) + 1.0;
  next_encoder_ = scenario_.start_time + k * period;
  return s;
}

FrameInfo Simulator::captureFrame(uint8_t* out, size_t out_step)
{
  return camera_.capture(base_.pose(), base_.linearVelocity(), base_.angularVelocity(), out, out_step);
}

Simulator::NextEvents Simulator::nextEvents() const
{
  NextEvents e;
  const double te = next_encoder_, tf = camera_.nextCaptureTime();
  e.t = std::min(te, tf);
  e.encoder = te <= e.t;
  e.frame = tf <= e.t;
  return e;
}

}  // namespace ceiling_lamp_nav

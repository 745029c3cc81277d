#include "identune/analysis/continuous_loop.h"

#include <fmt/format.h>

#include <Eigen/Core>
#include <cmath>
#include <cstddef>

#include "identune/analysis/error.h"
#include "identune/analysis/state_space.h"

namespace identune::analysis {
namespace {

constexpr double kMaxSteps = 1e7;

// The stacked loop x = [x_C; x_F; x_G] with its algebraic part. Eval returns the
// derivative and the signals at one instant, given the plant's delayed input u(t - theta)
// (ignored without deadtime, where u(t) is solved from the loop equation instead).
class Loop {
 public:
  Loop(const TransferFunction& plant, const TransferFunction& feedback,
       const TransferFunction& setpoint)
      : c_(Realize(feedback)),
        f_(Realize(setpoint)),
        g_(Realize(plant)),
        delayed_(plant.delay_s() > 0.0),
        nc_(c_.state_dimension()),
        nf_(f_.state_dimension()),
        ng_(g_.state_dimension()) {
    if (!delayed_ && 1.0 + c_.D * g_.D == 0.0) {
      throw InvalidInput("ill-posed loop: without deadtime 1 + C(inf) G(inf) is 0");
    }
  }

  Eigen::Index size() const { return nc_ + nf_ + ng_; }

  struct Signals {
    double y, u;
  };

  Signals Eval(const Eigen::VectorXd& x, double u_delayed, Eigen::VectorXd& dx) const {
    const auto xc = x.segment(0, nc_);
    const auto xf = x.segment(nc_, nf_);
    const auto xg = x.segment(nc_ + nf_, ng_);
    constexpr double r = 1.0;
    const double w = f_.C.dot(xf) + f_.D * r - c_.C.dot(xc);  // u = w - D_C y
    const double cg = g_.C.dot(xg);
    Signals s{};
    if (delayed_) {
      s.y = cg + g_.D * u_delayed;
      s.u = w - c_.D * s.y;
    } else {
      u_delayed = (w - c_.D * cg) / (1.0 + c_.D * g_.D);
      s.u = u_delayed;
      s.y = cg + g_.D * s.u;
    }
    dx.segment(0, nc_).noalias() = c_.A * xc;
    dx.segment(0, nc_) += c_.B * s.y;
    dx.segment(nc_, nf_).noalias() = f_.A * xf;
    dx.segment(nc_, nf_) += f_.B * r;
    dx.segment(nc_ + nf_, ng_).noalias() = g_.A * xg;
    dx.segment(nc_ + nf_, ng_) += g_.B * u_delayed;
    return s;
  }

 private:
  StateSpace c_, f_, g_;
  bool delayed_;
  Eigen::Index nc_, nf_, ng_;
};

}  // namespace

ContinuousStepResponse SimulateContinuousStep(const TransferFunction& plant,
                                              const TransferFunction& feedback,
                                              const TransferFunction& setpoint, double max_step_s,
                                              double horizon_s) {
  if (feedback.delay_s() != 0.0 || setpoint.delay_s() != 0.0) {
    throw InvalidInput("the controller must not have a deadtime; put it in the plant");
  }
  if (!std::isfinite(max_step_s) || max_step_s <= 0.0) {
    throw InvalidInput(fmt::format("integration step {} s is not positive", max_step_s));
  }
  if (!std::isfinite(horizon_s) || horizon_s < max_step_s) {
    throw InvalidInput(
        fmt::format("horizon {} s is shorter than the step {} s", horizon_s, max_step_s));
  }
  const double theta = plant.delay_s();
  // The largest step <= max_step_s that divides theta; the tolerance keeps a ratio that
  // is whole up to rounding (0.0188 / 1e-4) from gaining a step.
  const double ratio = theta / max_step_s;
  if (ratio > kMaxSteps || horizon_s / max_step_s > kMaxSteps) {
    throw InvalidInput(
        fmt::format("deadtime {} s and horizon {} s need more than {:g} steps of {} s", theta,
                    horizon_s, kMaxSteps, max_step_s));
  }
  const auto lag = static_cast<std::ptrdiff_t>(std::ceil(ratio - 1e-9));
  const double h = lag > 0 ? theta / static_cast<double>(lag) : max_step_s;
  const auto steps = static_cast<std::ptrdiff_t>(std::ceil(horizon_s / h - 1e-9));

  const Loop loop(plant, feedback, setpoint);
  const auto total = static_cast<std::size_t>(steps) + 1;
  ContinuousStepResponse out;
  out.step_s = h;
  out.time.resize(total);
  out.y.resize(total);
  out.u.resize(total);
  // The input on step n: just after its start (out.u), at its midpoint and just before
  // its end. Step n of the plant sees those of step n - lag (zero before t = 0).
  std::vector<double> u_mid(total, 0.0), u_end(total, 0.0);

  const Eigen::Index n = loop.size();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n), next(n), stage(n), mid(n);
  Eigen::VectorXd k1(n), k2(n), k3(n), k4(n), end_slope(n);
  for (std::ptrdiff_t k = 0; k <= steps; ++k) {
    const std::ptrdiff_t past = k - lag;
    const auto at = [](const std::vector<double>& v, std::ptrdiff_t j) {
      return j >= 0 ? v[static_cast<std::size_t>(j)] : 0.0;
    };
    const double d0 = at(out.u, past), dm = at(u_mid, past), d1 = at(u_end, past);
    const auto i = static_cast<std::size_t>(k);
    out.time[i] = static_cast<double>(k) * h;
    const Loop::Signals start = loop.Eval(x, d0, k1);
    out.y[i] = start.y;
    out.u[i] = start.u;
    if (k == steps) break;
    stage = x + (h / 2) * k1;
    loop.Eval(stage, dm, k2);
    stage = x + (h / 2) * k2;
    loop.Eval(stage, dm, k3);
    stage = x + h * k3;
    loop.Eval(stage, d1, k4);
    next = x + (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4);
    u_end[i] = loop.Eval(next, d1, end_slope).u;
    mid = (x + next) / 2 + (h / 8) * (k1 - end_slope);
    u_mid[i] = loop.Eval(mid, dm, stage).u;
    x.swap(next);
  }
  return out;
}

}  // namespace identune::analysis

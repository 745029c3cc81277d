#include "identune/design/refined_pid.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "identune/analysis/error.h"
#include "pid_response.h"
#include "pid_step.h"

namespace identune::design {
namespace {

double Finite(double value, const char* name) {
  if (!std::isfinite(value)) throw InvalidInput(fmt::format("{} is not a finite number", name));
  return value;
}

}  // namespace

PidGains::PidGains(double Kp, double Ti, double Td, double b, double N, std::optional<double> umin,
                   std::optional<double> umax, std::optional<double> Tt)
    : Kp_(Finite(Kp, "Kp")),
      Ti_(Ti == std::numeric_limits<double>::infinity() ? Ti : Finite(Ti, "Ti")),
      Td_(Finite(Td, "Td")),
      b_(Finite(b, "b")),
      N_(Finite(N, "N")) {
  if (Kp_ == 0.0) throw InvalidInput("Kp is 0");
  if (Ti_ <= 0.0) throw InvalidInput(fmt::format("Ti {} s is not positive", Ti_));
  if (Td_ < 0.0) throw InvalidInput(fmt::format("Td {} s is negative", Td_));
  if (b_ < 0.0) throw InvalidInput(fmt::format("b {} is negative", b_));
  if (N_ <= 0.0) throw InvalidInput(fmt::format("N {} is not positive", N_));
  umin_ = umin ? Finite(*umin, "umin") : -std::numeric_limits<double>::infinity();
  umax_ = umax ? Finite(*umax, "umax") : std::numeric_limits<double>::infinity();
  if (!(umin_ < umax_)) {
    throw InvalidInput(fmt::format("umin {} is not below umax {}", umin_, umax_));
  }
  // Without integral action (Ti infinite) there is nothing to wind up: ao = h/Tt = 0.
  Tt_ = Tt ? Finite(*Tt, "Tt") : (Td_ > 0.0 && std::isfinite(Ti_) ? std::sqrt(Ti_ * Td_) : Ti_);
  if (Tt_ <= 0.0) throw InvalidInput(fmt::format("Tt {} s is not positive", Tt_));
}

namespace {

// A Rational in s (ascending powers) as a TransferFunction (descending powers).
analysis::TransferFunction Descending(detail::Rational r) {
  std::reverse(r.num.begin(), r.num.end());
  std::reverse(r.den.begin(), r.den.end());
  return {r.num, r.den};
}

const detail::Rational kS{{0.0, 1.0}, {1.0}};

}  // namespace

PidGains PidGains::WithFilter(const MeasurementFilter& filter) const {
  if (filter.order < 0 || filter.order > 2) {
    throw InvalidInput(fmt::format("filter order {} is not 0, 1 or 2", filter.order));
  }
  if (filter.order != 0 && !(filter.Tf > 0.0 && std::isfinite(filter.Tf))) {
    throw InvalidInput(fmt::format("Tf {} s is not positive", filter.Tf));
  }
  PidGains g = *this;
  g.filter_ = filter.order == 0 ? MeasurementFilter{} : filter;
  return g;
}

analysis::TransferFunction PidGains::Feedback() const {
  return Descending(detail::ContinuousFeedback(*this, kS));
}

analysis::TransferFunction PidGains::SetPoint() const {
  if (std::isinf(Ti_) && b_ == 0.0) {
    throw InvalidInput("the set-point path is zero: b = 0 without integral action");
  }
  return Descending(detail::ContinuousPidPath(Kp_, b_, Ti_, 0.0, N_, kS));
}

PidCoefficients Discretize(const PidGains& gains, double Ts) {
  if (!std::isfinite(Ts) || Ts <= 0.0) {
    throw InvalidInput(fmt::format("Ts {} s is not positive", Ts));
  }
  PidCoefficients c;
  const double h = Ts;
  c.Kp = gains.Kp();
  c.b = gains.b();
  c.bi = gains.Kp() * h / gains.Ti();
  c.ad = gains.Td() / (gains.Td() + gains.N() * h);
  c.bd = gains.Kp() * gains.N() * c.ad;
  c.ao = h / gains.Tt();
  c.umin = gains.umin();
  c.umax = gains.umax();
  const MeasurementFilter& f = gains.filter();
  if (f.order != 0) {
    const double p = f.Tf / h;
    c.filter_order = f.order;
    c.ad = 0.0;
    c.bd = gains.Kp() * gains.Td() / h;
    if (f.order == 1) {
      c.f0 = 1.0 / (1.0 + p);
      c.f1 = p * c.f0;
    } else {
      c.f0 = 1.0 / (p * p + std::numbers::sqrt2 * p + 1.0);
      c.f1 = (2.0 * p * p + std::numbers::sqrt2 * p) * c.f0;
      c.f2 = -(p * p) * c.f0;
    }
  }
  return c;
}

void CheckSampleTime(const PidGains& gains, double Ts) {
  Discretize(gains, Ts);
  if (std::isfinite(gains.Ti()) && Ts >= gains.Ti()) {
    throw InvalidInput(fmt::format(
        "Ts {} s is not below Ti {} s: the integral would act more than fully in one sample "
        "(bi = Kp Ts/Ti >= Kp)",
        Ts, gains.Ti()));
  }
  if (gains.has_limits() && Ts >= gains.Tt()) {
    throw InvalidInput(fmt::format(
        "Ts {} s is not below the tracking time Tt {} s: anti-windup would over-correct "
        "(ao = Ts/Tt >= 1)",
        Ts, gains.Tt()));
  }
}

analysis::DiscreteFilter DiscreteFeedback(const PidCoefficients& c) {
  const detail::Rational q{{0.0, 1.0}, {1.0}};
  if (c.filter_order == 0) {
    detail::Rational C = detail::SampledPid(c, q / (1.0 - q), 1.0 - q, q);
    return {std::move(C.num), std::move(C.den)};
  }
  // ad = 0: the derivative is bd (1 - z^-1), without a pole of its own.
  const detail::Rational pid = c.Kp + c.bi * (q / (1.0 - q)) + c.bd * (1.0 - q);
  const std::vector<double> filter_den = c.filter_order == 1
                                             ? std::vector<double>{1.0, -c.f1}
                                             : std::vector<double>{1.0, -c.f1, -c.f2};
  return {detail::Multiply(pid.num, {c.f0}), detail::Multiply(pid.den, filter_den)};
}

double RefinedPid::Step(double r, double y) {
  detail::PidState state{I_, D_, y_prev_, y_prev2_};
  const double u = detail::PidStep(c_, state, r, y);
  I_ = state.I;
  D_ = state.D;
  y_prev_ = state.y_prev;
  y_prev2_ = state.y_prev2;
  return u;
}

}  // namespace identune::design

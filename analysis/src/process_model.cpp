#include "identune/analysis/process_model.h"

#include <fmt/format.h>

#include <cmath>
#include <utility>

#include "identune/analysis/error.h"

namespace identune::analysis {
namespace {

void RequireFinite(double value, const char* name) {
  if (!std::isfinite(value)) throw InvalidInput(fmt::format("{} is not a finite number", name));
}

void RequireDeadtime(double theta) {
  RequireFinite(theta, "theta");
  if (theta < 0.0) throw InvalidInput(fmt::format("theta {} s is negative", theta));
}

}  // namespace

ProcessModel::ProcessModel(double numerator_gain, std::vector<double> den, double theta)
    : numerator_gain_(numerator_gain), den_(std::move(den)), theta_(theta) {}

ProcessModel ProcessModel::FirstOrder(double K, double tau, double theta) {
  RequireFinite(K, "K");
  RequireFinite(tau, "tau");
  if (tau <= 0.0) throw InvalidInput(fmt::format("tau {} s is not positive", tau));
  RequireDeadtime(theta);
  return ProcessModel(K, {1.0, 1.0 / tau}, theta);
}

ProcessModel ProcessModel::SecondOrder(double b0, double a1, double a0, double theta) {
  RequireFinite(b0, "b0");
  RequireFinite(a1, "a1");
  RequireFinite(a0, "a0");
  if (b0 == 0.0) throw InvalidInput("b0 is 0");
  RequireDeadtime(theta);
  return ProcessModel(b0, {1.0, a1, a0}, theta);
}

ProcessModel ProcessModel::ThirdOrder(double b0, double a2, double a1, double a0, double theta) {
  RequireFinite(b0, "b0");
  RequireFinite(a2, "a2");
  RequireFinite(a1, "a1");
  RequireFinite(a0, "a0");
  if (b0 == 0.0) throw InvalidInput("b0 is 0");
  RequireDeadtime(theta);
  return ProcessModel(b0, {1.0, a2, a1, a0}, theta);
}

ProcessModel ProcessModel::FromTransferFunction(const TransferFunction& g) {
  if (g.num().size() != 1) {
    throw InvalidInput(fmt::format(
        "numerator has degree {}; process models have a constant numerator", g.num().size() - 1));
  }
  const double b0 = g.num().front();
  const std::vector<double>& den = g.den();  // monic
  switch (g.order()) {
    case 1:
      if (den[1] <= 0.0) {
        throw InvalidInput(
            fmt::format("first-order denominator s + {} has no positive time constant", den[1]));
      }
      return FirstOrder(b0 / den[1], 1.0 / den[1], g.delay_s());
    case 2:
      return SecondOrder(b0, den[1], den[2], g.delay_s());
    case 3:
      return ThirdOrder(b0, den[1], den[2], den[3], g.delay_s());
    default:
      throw InvalidInput(
          fmt::format("denominator has degree {}; process models have order 1, 2 or 3", g.order()));
  }
}

std::optional<double> ProcessModel::tau() const {
  if (order() != 1) return std::nullopt;
  return 1.0 / den_[1];
}

std::optional<double> ProcessModel::StaticGain() const {
  if (order() == 1) return numerator_gain_;
  if (den_.back() == 0.0) return std::nullopt;
  return numerator_gain_ / den_.back();
}

TransferFunction ProcessModel::ToTransferFunction() const {
  if (order() == 1) return TransferFunction({numerator_gain_ * den_[1]}, den_, theta_);
  return TransferFunction({numerator_gain_}, den_, theta_);
}

}  // namespace identune::analysis

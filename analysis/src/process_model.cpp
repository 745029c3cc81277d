#include "identune/analysis/process_model.h"

#include <fmt/format.h>

#include <cmath>
#include <string>
#include <utility>

#include "identune/analysis/error.h"

namespace identune::analysis {
namespace {

constexpr ProcessStructure kP1D{1, false, false}, kP2D{2, false, false}, kP3D{3, false, false},
    kP1DZ{1, true, false}, kP2DZ{2, true, false}, kP3DZ{3, true, false}, kP0DI{0, false, true},
    kP1DI{1, false, true}, kP2DI{2, false, true};

void RequireFinite(double value, const char* name) {
  if (!std::isfinite(value)) throw InvalidInput(fmt::format("{} is not a finite number", name));
}

void RequireDeadtime(double theta) {
  RequireFinite(theta, "theta");
  if (theta < 0.0) throw InvalidInput(fmt::format("theta {} s is negative", theta));
}

void RequireTimeConstant(double tau) {
  RequireFinite(tau, "tau");
  if (tau <= 0.0) throw InvalidInput(fmt::format("tau {} s is not positive", tau));
}

void RequireNonZero(double value, const char* name) {
  RequireFinite(value, name);
  if (value == 0.0) throw InvalidInput(fmt::format("{} is 0", name));
}

}  // namespace

ProcessModel::ProcessModel(ProcessStructure structure, double numerator_gain,
                           std::vector<double> num, std::vector<double> den, double theta)
    : structure_(structure),
      numerator_gain_(numerator_gain),
      num_(std::move(num)),
      den_(std::move(den)),
      theta_(theta) {}

ProcessModel ProcessModel::FirstOrder(double K, double tau, double theta) {
  RequireFinite(K, "K");
  RequireTimeConstant(tau);
  RequireDeadtime(theta);
  const double pole = 1.0 / tau;
  return ProcessModel(kP1D, K, {K * pole}, {1.0, pole}, theta);
}

ProcessModel ProcessModel::SecondOrder(double b0, double a1, double a0, double theta) {
  RequireFinite(b0, "b0");
  RequireFinite(a1, "a1");
  RequireFinite(a0, "a0");
  if (b0 == 0.0) throw InvalidInput("b0 is 0");
  RequireDeadtime(theta);
  return ProcessModel(kP2D, b0, {b0}, {1.0, a1, a0}, theta);
}

ProcessModel ProcessModel::ThirdOrder(double b0, double a2, double a1, double a0, double theta) {
  RequireFinite(b0, "b0");
  RequireFinite(a2, "a2");
  RequireFinite(a1, "a1");
  RequireFinite(a0, "a0");
  if (b0 == 0.0) throw InvalidInput("b0 is 0");
  RequireDeadtime(theta);
  return ProcessModel(kP3D, b0, {b0}, {1.0, a2, a1, a0}, theta);
}

ProcessModel ProcessModel::FirstOrderWithZero(double K, double Tz, double tau, double theta) {
  RequireFinite(K, "K");
  RequireFinite(Tz, "Tz");
  RequireTimeConstant(tau);
  RequireDeadtime(theta);
  const double pole = 1.0 / tau;
  return ProcessModel(kP1DZ, K, {K * Tz * pole, K * pole}, {1.0, pole}, theta);
}

ProcessModel ProcessModel::SecondOrderWithZero(double b1, double b0, double a1, double a0,
                                               double theta) {
  RequireFinite(b1, "b1");
  const ProcessModel lag = SecondOrder(b0, a1, a0, theta);
  return ProcessModel(kP2DZ, b0, {b1, b0}, lag.den_, theta);
}

ProcessModel ProcessModel::ThirdOrderWithZero(double b1, double b0, double a2, double a1,
                                              double a0, double theta) {
  RequireFinite(b1, "b1");
  const ProcessModel lag = ThirdOrder(b0, a2, a1, a0, theta);
  return ProcessModel(kP3DZ, b0, {b1, b0}, lag.den_, theta);
}

ProcessModel ProcessModel::Integrating(double K, double theta) {
  RequireNonZero(K, "K");
  RequireDeadtime(theta);
  return ProcessModel(kP0DI, K, {K}, {1.0, 0.0}, theta);
}

ProcessModel ProcessModel::FirstOrderIntegrating(double K, double tau, double theta) {
  RequireNonZero(K, "K");
  RequireTimeConstant(tau);
  RequireDeadtime(theta);
  const double pole = 1.0 / tau;
  return ProcessModel(kP1DI, K, {K * pole}, {1.0, pole, 0.0}, theta);
}

ProcessModel ProcessModel::SecondOrderIntegrating(double b0, double a1, double a0, double theta) {
  const ProcessModel lag = SecondOrder(b0, a1, a0, theta);
  return ProcessModel(kP2DI, b0, {b0}, {1.0, a1, a0, 0.0}, theta);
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

ProcessModel ProcessModel::FromTransferFunction(const TransferFunction& g,
                                                ProcessStructure structure) {
  ThrowIfInvalid(structure);
  const std::string code = structure.Code();
  if (g.order() != structure.denominator_degree()) {
    throw InvalidInput(fmt::format("denominator has degree {}; a {} model has degree {}",
                                   g.order(), code, structure.denominator_degree()));
  }
  const std::size_t max_num = structure.zero ? 2 : 1;
  if (g.num().size() > max_num) {
    throw InvalidInput(fmt::format("numerator has degree {}; a {} model has degree {}",
                                   g.num().size() - 1, code, max_num - 1));
  }
  // Numerator padded to {b1, b0} with a zero (the normalised one drops a leading 0).
  std::vector<double> num = g.num();
  while (num.size() < max_num) num.insert(num.begin(), 0.0);
  const std::vector<double>& den = g.den();  // monic
  if (structure.integrator && den.back() != 0.0) {
    throw InvalidInput(fmt::format("denominator has den(0) = {}; a {} model has a pole at s = 0",
                                   den.back(), code));
  }
  if (!structure.integrator && structure.poles == 1 && den[1] <= 0.0) {
    throw InvalidInput(
        fmt::format("first-order denominator s + {} has no positive time constant", den[1]));
  }
  const double theta = g.delay_s();
  if (structure == kP1D) return FirstOrder(num[0] / den[1], 1.0 / den[1], theta);
  if (structure == kP2D) return SecondOrder(num[0], den[1], den[2], theta);
  if (structure == kP3D) return ThirdOrder(num[0], den[1], den[2], den[3], theta);
  if (structure == kP1DZ) {
    RequireNonZero(num[1], "b0");
    return FirstOrderWithZero(num[1] / den[1], num[0] / num[1], 1.0 / den[1], theta);
  }
  if (structure == kP2DZ) return SecondOrderWithZero(num[0], num[1], den[1], den[2], theta);
  if (structure == kP3DZ) {
    return ThirdOrderWithZero(num[0], num[1], den[1], den[2], den[3], theta);
  }
  if (structure == kP0DI) return Integrating(num[0], theta);
  if (den[1] <= 0.0 && structure == kP1DI) {
    throw InvalidInput(fmt::format(
        "denominator s (s + {}) has no positive time constant besides the integrator", den[1]));
  }
  if (structure == kP1DI) return FirstOrderIntegrating(num[0] / den[1], 1.0 / den[1], theta);
  return SecondOrderIntegrating(num[0], den[1], den[2], theta);  // P2DI
}

ProcessModel ProcessModel::WithInput(const InputMap& input) const {
  ThrowIfInvalid(input);
  ProcessModel model = *this;
  model.input_ = input;
  return model;
}

std::optional<double> ProcessModel::tau() const {
  if (structure_.poles != 1) return std::nullopt;
  return 1.0 / den_[1];
}

std::optional<double> ProcessModel::Tz() const {
  if (structure_ != kP1DZ) return std::nullopt;
  return num_[0] / num_[1];
}

std::optional<double> ProcessModel::StaticGain() const {
  if (structure_.integrator) return std::nullopt;
  if (structure_.poles == 1) return numerator_gain_;
  if (den_.back() == 0.0) return std::nullopt;
  return numerator_gain_ / den_.back();
}

TransferFunction ProcessModel::ToTransferFunction() const {
  return TransferFunction(num_, den_, theta_);
}

}  // namespace identune::analysis

#include "identune/analysis/simulation.h"

#include <fmt/format.h>

#include <Eigen/LU>
#include <array>
#include <cstddef>

#include "identune/analysis/error.h"
#include "identune/analysis/plant_step.h"

namespace identune::analysis {
namespace {

// The recursion of discretization.h with the matrices copied into flat arrays. kN > 0 fixes
// the state dimension at compile time so that the inner products unroll (orders 1-3 are
// what identune fits and simulates millions of times); kN = 0 handles any order.
template <int kN>
void Run(const SampledPlant& plant, std::span<const double> u, std::span<double> y,
         const InitialState& initial, double* x, double* next, const double* phi,
         const double* gamma_a, const double* gamma_b, const double* c) {
  const int n = kN > 0 ? kN : plant.state_dimension();
  const std::ptrdiff_t d = plant.delay_samples();
  const bool has_fraction = plant.fractional_delay_s() > 0.0;
  const double D = plant.D();
  const double u_before = initial.u_before;
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(u.size());
  auto input = [&](std::ptrdiff_t j) { return j < 0 ? u_before : u[static_cast<std::size_t>(j)]; };

  for (std::ptrdiff_t k = 0; k < count; ++k) {
    const double u_old = input(k - d - 1);  // u[k-d-1]
    const double u_new = input(k - d);      // u[k-d]
    double out = StateOutput(n, c, x);
    if (D != 0.0) out += D * (has_fraction ? u_old : u_new);
    y[static_cast<std::size_t>(k)] = out;
    AdvanceState(n, phi, gamma_a, gamma_b, x, u_old, u_new, next);
    for (int i = 0; i < n; ++i) x[i] = next[i];
  }
}

}  // namespace

void Simulate(const SampledPlant& plant, std::span<const double> u, std::span<double> y,
              const InitialState& initial) {
  const int n = plant.state_dimension();
  if (y.size() != u.size()) {
    throw InvalidInput(fmt::format("output buffer has {} samples, input {}", y.size(), u.size()));
  }
  if (initial.x.size() != 0 && initial.x.size() != n) {
    throw InvalidInput(
        fmt::format("initial state has {} entries, the plant {} states", initial.x.size(), n));
  }
  // Row-major copies: phi[i*n + j] = Phi(i, j).
  constexpr std::size_t kStack = 8;
  std::array<double, kStack * kStack> phi_stack{};
  std::array<double, kStack * 5> vec_stack{};
  std::vector<double> heap;
  double* phi = phi_stack.data();
  double* vec = vec_stack.data();
  const auto stride = static_cast<std::ptrdiff_t>(n);
  if (stride > static_cast<std::ptrdiff_t>(kStack)) {
    heap.resize(static_cast<std::size_t>(n) * n + 5 * static_cast<std::size_t>(n));
    phi = heap.data();
    vec = heap.data() + static_cast<std::ptrdiff_t>(n) * n;
  }
  double* gamma_a = vec;
  double* gamma_b = vec + n;
  double* c = vec + 2 * stride;
  double* x = vec + 3 * stride;
  double* next = vec + 4 * stride;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) phi[i * n + j] = plant.Phi()(i, j);
    gamma_a[i] = plant.Gamma_a()(i);
    gamma_b[i] = plant.Gamma_b()(i);
    c[i] = plant.C()(i);
    x[i] = initial.x.size() == 0 ? 0.0 : initial.x(i);
  }
  switch (n) {
    case 1:
      Run<1>(plant, u, y, initial, x, next, phi, gamma_a, gamma_b, c);
      break;
    case 2:
      Run<2>(plant, u, y, initial, x, next, phi, gamma_a, gamma_b, c);
      break;
    case 3:
      Run<3>(plant, u, y, initial, x, next, phi, gamma_a, gamma_b, c);
      break;
    default:
      Run<0>(plant, u, y, initial, x, next, phi, gamma_a, gamma_b, c);
      break;
  }
}

PlantStepper::PlantStepper(const SampledPlant& plant, const InitialState& initial)
    : plant_(&plant), flat_(Flatten(plant)), u_before_(initial.u_before) {
  const int n = plant.state_dimension();
  if (initial.x.size() != 0 && initial.x.size() != n) {
    throw InvalidInput(
        fmt::format("initial state has {} entries, the plant {} states", initial.x.size(), n));
  }
  if (plant.delay_samples() == 0 && plant.fractional_delay_s() == 0.0) feedthrough_ = plant.D();
  x_.assign(static_cast<std::size_t>(n), 0.0);
  for (int i = 0; i < n && initial.x.size() != 0; ++i) {
    x_[static_cast<std::size_t>(i)] = initial.x(i);
  }
  next_.resize(x_.size());
  ring_.assign(static_cast<std::size_t>(plant.delay_samples()) + 1, initial.u_before);
}

double PlantStepper::Past(std::ptrdiff_t j) const {
  if (j < 0) return u_before_;
  return ring_[static_cast<std::size_t>(j) % ring_.size()];
}

double PlantStepper::Output() const {
  if (feedthrough_ != 0.0) {
    throw InvalidInput(
        "the plant passes u[k] straight to y[k]: y[k] = FreeOutput() + feedthrough() u[k]");
  }
  return FreeOutput();
}

double PlantStepper::FreeOutput() const {
  const std::ptrdiff_t d = plant_->delay_samples();
  double y = StateOutput(static_cast<int>(x_.size()), flat_.c.data(), x_.data());
  if (plant_->D() != 0.0 && feedthrough_ == 0.0) {
    y += plant_->D() * (plant_->fractional_delay_s() > 0.0 ? Past(k_ - d - 1) : Past(k_ - d));
  }
  return y;
}

void PlantStepper::Advance(double u) {
  const std::ptrdiff_t d = plant_->delay_samples();
  const double u_old = Past(k_ - d - 1);
  const double u_new = d == 0 ? u : Past(k_ - d);
  AdvanceState(static_cast<int>(x_.size()), flat_.phi.data(), flat_.gamma_a.data(),
               flat_.gamma_b.data(), x_.data(), u_old, u_new, next_.data());
  x_.swap(next_);
  ring_[static_cast<std::size_t>(k_) % ring_.size()] = u;
  ++k_;
}

std::vector<double> Simulate(const SampledPlant& plant, std::span<const double> u,
                             const InitialState& initial) {
  std::vector<double> y(u.size());
  Simulate(plant, u, y, initial);
  return y;
}

Eigen::VectorXd SteadyState(const SampledPlant& plant, double u) {
  const Eigen::Index n = plant.state_dimension();
  const Eigen::MatrixXd I_minus_Phi = Eigen::MatrixXd::Identity(n, n) - plant.Phi();
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(I_minus_Phi);
  if (!lu.isInvertible()) {
    throw InvalidInput("plant has a pole at s = 0: it has no steady state for a constant input");
  }
  return lu.solve((plant.Gamma_a() + plant.Gamma_b()) * u);
}

std::vector<double> StepResponse(const TransferFunction& g, double Ts, std::size_t samples,
                                 double amplitude) {
  const SampledPlant plant(g, Ts);
  const std::vector<double> u(samples, amplitude);
  return Simulate(plant, u);
}

}  // namespace identune::analysis

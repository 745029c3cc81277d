#include "realistic_recording.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <span>
#include <utility>

#include "identune/analysis/discretization.h"
#include "identune/analysis/error.h"
#include "identune/analysis/random.h"
#include "identune/analysis/simulation.h"
#include "identune/analysis/transfer_function.h"

namespace identune::testing {
namespace {

using analysis::Random;
constexpr double kPi = std::numbers::pi;

// A stream of its own for each scenario: the seed hashed with the scenario's salt.
Random Stream(std::uint64_t seed, std::uint64_t salt) {
  Random mix(seed ^ (salt * 0xD1B54A32D192ED03ULL));
  return Random(mix.Next());
}

// step * round(x / step); "+ 0.0" turns -0 into +0, so a standstill reads exactly "0".
double Quantise(double x, double step) { return step * std::round(x / step) + 0.0; }

// Stationary first-order low-pass filtered Gaussian noise of standard deviation `sd`.
std::vector<double> ColouredNoise(Random& random, std::size_t n, double sd, double pole) {
  std::vector<double> e(n);
  double state = sd * random.Normal();
  const double drive = sd * std::sqrt(1.0 - pole * pole);
  for (double& value : e) {
    value = state;
    state = pole * state + drive * random.Normal();
  }
  return e;
}

// Exact ZOH of K e^(-theta s)/(tau s + 1) driven by v, from rest (v = 0 before k = 0).
// With theta = d Ts + eps the held, delayed input is v[k-d-1] for the first eps of the
// step and v[k-d] for the rest: x[k+1] = a x[k] + ga v[k-d-1] + gb v[k-d], a = e^(-Ts/tau),
// gb = K (1 - e^(-(Ts-eps)/tau)), ga = K (1 - a) - gb. With `stiction` the lag stops dead
// (x = 0 exactly) once it is undriven over a whole step and slower than 0.5 units.
std::vector<double> SimulateLag(double K, double tau, double theta, double Ts,
                                std::span<const double> v, bool stiction = false) {
  const auto d = static_cast<std::ptrdiff_t>(std::floor(theta / Ts));
  const double eps = std::max(0.0, theta - static_cast<double>(d) * Ts);
  const double a = std::exp(-Ts / tau);
  const double gb = K * (1.0 - std::exp(-(Ts - eps) / tau));
  const double ga = K * (1.0 - a) - gb;
  const auto n = static_cast<std::ptrdiff_t>(v.size());
  const auto past = [&](std::ptrdiff_t j) { return j >= 0 ? v[static_cast<std::size_t>(j)] : 0.0; };
  std::vector<double> x(v.size());
  double state = 0.0;
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    x[static_cast<std::size_t>(k)] = state;
    const double early = past(k - d - 1), late = past(k - d);
    state = a * state + ga * early + gb * late;
    if (stiction && early == 0.0 && late == 0.0 && std::abs(state) < 0.5) state = 0.0;
  }
  return x;
}

// Exact ZOH response of num/den e^(-theta s) to v from rest, by the reference simulator.
std::vector<double> SimulateTf(std::vector<double> num, std::vector<double> den, double theta,
                               double Ts, std::span<const double> v) {
  const analysis::SampledPlant plant(analysis::TransferFunction(num, den, theta), Ts);
  return analysis::Simulate(plant, v);
}

// y = Quantise(x + noise) sample by sample.
std::vector<double> Measure(const std::vector<double>& x, const std::vector<double>& noise,
                            double step) {
  std::vector<double> y(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) y[k] = Quantise(x[k] + noise[k], step);
  return y;
}

// Holds of `hold(random)` samples at `level(random)` until n samples are filled.
template <typename Hold, typename Level>
std::vector<double> Staircase(Random& random, std::size_t n, Hold hold, Level level) {
  std::vector<double> u;
  u.reserve(n);
  while (u.size() < n) {
    const std::size_t length = hold(random);
    u.insert(u.end(), std::min(length, n - u.size()), level(random));
  }
  return u;
}

double UniformIn(Random& random, double lo, double hi) { return lo + (hi - lo) * random.Uniform(); }

RealisticRecording PaperPlant(std::string name, std::uint64_t seed, std::uint64_t salt,
                              std::size_t samples, std::size_t hold_min, std::size_t hold_span) {
  Random random = Stream(seed, salt);
  RealisticRecording r{.name = std::move(name),
                       .Ts = 0.001,
                       .family = "P2D",
                       .truth = {1778.0, 81.15, 1813.0, 0.0188},
                       .truth_names = {"b0", "a1", "a0", "delay_s"}};
  r.u = Staircase(
      random, samples,
      [&](Random& rnd) {
        return hold_min + static_cast<std::size_t>(rnd.Next() % (hold_span + 1));
      },
      [](Random& rnd) { return 5.0 * rnd.Uniform(); });
  const auto x = SimulateTf({1778.0}, {1.0, 81.15, 1813.0}, 0.0188, r.Ts, r.u);
  r.y = Measure(x, ColouredNoise(random, samples, 0.01, 0.9), 0.005);
  return r;
}

}  // namespace

RealisticRecording DeadZoneMotor(std::uint64_t seed) {
  constexpr double kTs = 0.01, kK = 34.0, kTau = 0.28, kTheta = 0.023;
  constexpr double kLo = -2.3, kHi = 1.9;
  constexpr double kLevels[] = {0, 0.5, 1, 1.5, 2, 0,  -0.5, -1, -1.5, -2, 0,
                                2, 4,   6, 8,   0, -2, -4,   -6, -8,   0};
  RealisticRecording r{.name = "dead_zone_motor",
                       .Ts = kTs,
                       .family = "P1D",
                       .dead_zone = true,
                       .c_lo = kLo,
                       .c_hi = kHi,
                       .truth = {kK, kTau, kTheta},
                       .truth_names = {"K", "tau", "delay_s"}};
  for (double level : kLevels) r.u.insert(r.u.end(), 300, level);
  std::vector<double> v(r.u.size());
  for (std::size_t k = 0; k < v.size(); ++k) {
    const double w = r.u[k];
    v[k] = w > kHi ? w - kHi : (w < kLo ? w - kLo : 0.0);
  }
  const auto speed = SimulateLag(kK, kTau, kTheta, kTs, v, /*stiction=*/true);
  Random random = Stream(seed, 1);
  const auto noise = ColouredNoise(random, v.size(), 0.3, 0.7);
  double phase = 2.0 * kPi * random.Uniform();  // shaft angle [rad]
  r.y.resize(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (speed[k] == 0.0) continue;  // standing still: the sensor reads exactly 0
    phase += 2.0 * kPi * speed[k] / 60.0 * kTs;
    const double ripple = 0.015 * std::abs(speed[k]) * std::sin(phase);
    r.y[k] = Quantise(speed[k] + ripple + noise[k], 0.5);
  }
  return r;
}

RealisticRecording ShortHoldStable(std::uint64_t seed, std::size_t samples) {
  return PaperPlant("short_hold_stable", seed, 2, samples, 40, 0);
}

RealisticRecording LongHoldStable(std::uint64_t seed) {
  return PaperPlant("long_hold_stable", seed, 3, 20000, 300, 200);
}

RealisticRecording PositionStaircase(std::uint64_t seed) {
  constexpr double kTs = 0.001, kK = 2.0, kTau = 0.05, kTheta = 0.012, kU0 = 0.3;
  constexpr std::size_t kSamples = 20000, kStep = 300;
  constexpr double kStepS = static_cast<double>(kStep) * kTs;
  RealisticRecording r{.name = "position_staircase",
                       .Ts = kTs,
                       .family = "P1DI",
                       .truth = {kK, kTau, kTheta, kU0},
                       .truth_names = {"K", "tau", "delay_s", "u0"}};
  Random random = Stream(seed, 4);
  // Each step moves the settled position by K w 0.3 s (at most 0.9); a step that would
  // leave [-1.5, 1.5] is reversed, and the lag adds at most K tau |w| = 0.15 on top.
  double planned = 0.0;
  r.u = Staircase(
      random, kSamples, [](Random&) { return kStep; },
      [&](Random& rnd) {
        double w = rnd.Uniform() < 0.2 ? 0.0 : UniformIn(rnd, 0.2, 1.5);
        if (rnd.Uniform() < 0.5) w = -w;
        if (std::abs(planned + kK * w * kStepS) > 1.5) w = -w;
        planned += kK * w * kStepS;
        return kU0 + w;
      });
  std::vector<double> v(r.u.size());
  for (std::size_t k = 0; k < v.size(); ++k) v[k] = r.u[k] - kU0;
  const auto x = SimulateTf({kK}, {kTau, 1.0, 0.0}, kTheta, kTs, v);
  r.y = Measure(x, ColouredNoise(random, kSamples, 0.0005, 0.9), 0.001);
  return r;
}

RealisticRecording FleetDrive(std::uint64_t seed) {
  constexpr double kTs = 0.001;
  constexpr std::size_t kSamples = 10000;
  Random random = Stream(seed, 5);
  const bool first_order = seed % 2 == 1;
  RealisticRecording r{.name = first_order ? "fleet_drive_p1d" : "fleet_drive_p2d",
                       .Ts = kTs,
                       .family = first_order ? "P1D" : "P2D"};
  r.u = Staircase(
      random, kSamples, [](Random&) { return std::size_t{200}; },
      [](Random& rnd) { return UniformIn(rnd, -3.0, 3.0); });
  const double K = UniformIn(random, 2.0, 4.0);
  const double theta = UniformIn(random, 0.0, 0.03);
  std::vector<double> x;
  if (first_order) {
    const double tau = UniformIn(random, 0.05, 0.15);
    r.truth = {K, tau, theta};
    r.truth_names = {"K", "tau", "delay_s"};
    x = SimulateLag(K, tau, theta, kTs, r.u);
  } else {
    double a1 = 0.0, a0 = 0.0;
    if (random.Uniform() < 0.5) {  // two real lags
      const double tau1 = UniformIn(random, 0.03, 0.12), tau2 = UniformIn(random, 0.005, 0.03);
      a1 = 1.0 / tau1 + 1.0 / tau2;
      a0 = 1.0 / (tau1 * tau2);
    } else {  // a damped pair
      const double wn = UniformIn(random, 15.0, 40.0), zeta = UniformIn(random, 0.4, 0.9);
      a1 = 2.0 * zeta * wn;
      a0 = wn * wn;
    }
    r.truth = {K * a0, a1, a0, theta};
    r.truth_names = {"b0", "a1", "a0", "delay_s"};
    x = SimulateTf({K * a0}, {1.0, a1, a0}, theta, kTs, r.u);
  }
  r.y = Measure(x, ColouredNoise(random, kSamples, 0.02, 0.9), 0.01);
  return r;
}

RealisticRecording ClosedLoopPosition(std::uint64_t seed) {
  constexpr double kTs = 0.001, kK = 0.08, kTau = 0.27, kTheta = 0.002, kU0 = -0.09;
  constexpr double kKp = 40.0, kKd = 2.0, kTf = 0.01, kLimit = 10.0;
  constexpr std::size_t kSamples = 25000;
  RealisticRecording r{.name = "closed_loop_position",
                       .Ts = kTs,
                       .family = "P1DI",
                       .truth = {kK, kTau, kTheta, kU0},
                       .truth_names = {"K", "tau", "delay_s", "u0"}};
  Random random = Stream(seed, 6);
  // The first hold is at r = 0, where the axis rests: the record starts in equilibrium.
  bool first = true;
  const auto setpoint = Staircase(
      random, kSamples,
      [](Random& rnd) { return 2000 + static_cast<std::size_t>(rnd.Next() % 2001); },
      [&](Random& rnd) { return std::exchange(first, false) ? 0.0 : UniformIn(rnd, -0.25, 0.25); });
  const auto noise = ColouredNoise(random, kSamples, 5e-5, 0.9);
  const analysis::SampledPlant plant(analysis::TransferFunction({kK}, {kTau, 1.0, 0.0}, kTheta),
                                     kTs);
  analysis::PlantStepper axis(plant);  // at rest: v = u - u0 = 0 before k = 0
  r.u.resize(kSamples);
  r.y.resize(kSamples);
  double derivative = 0.0, previous = 0.0;
  for (std::size_t k = 0; k < kSamples; ++k) {
    const double y = Quantise(axis.Output() + noise[k], 2e-4);
    if (k == 0) previous = y;
    // Backward-Euler Kd s/(Tf s + 1) on the measurement (no kick at set-point steps).
    derivative = (kTf * derivative + kKd * (y - previous)) / (kTf + kTs);
    previous = y;
    const double u = kKp * (setpoint[k] - y) - derivative + 0.05 * random.Normal();
    r.u[k] = std::clamp(u, -kLimit, kLimit);
    r.y[k] = y;
    axis.Advance(r.u[k] - kU0);
  }
  return r;
}

std::vector<RealisticRecording> AllScenarios(std::uint64_t seed) {
  return {DeadZoneMotor(seed),     ShortHoldStable(seed),    LongHoldStable(seed),
          PositionStaircase(seed), FleetDrive(2 * seed + 1), FleetDrive(2 * seed + 2),
          ClosedLoopPosition(seed)};
}

void WriteCsv(const RealisticRecording& recording, const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "w");
  if (file == nullptr) throw FileError(path + ": cannot open for writing");
  std::fprintf(file, "time,u,y\n");
  for (std::size_t k = 0; k < recording.u.size(); ++k) {
    std::fprintf(file, "%.17g,%.17g,%.17g\n", static_cast<double>(k) * recording.Ts, recording.u[k],
                 recording.y[k]);
  }
  if (std::fclose(file) != 0) throw FileError(path + ": write failed");
}

}  // namespace identune::testing

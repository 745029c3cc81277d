// A structure the library does not know, defined here and nowhere else: the fit template
// (ident/src/fit_structure.h) takes any definition of the structure interface of
// ident/src/model_structures.h. Adding it touched one place, the definition below (the
// test's registration in CMakeLists.txt aside): no library file names it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "fit_structure.h"
#include "identune/analysis/simulation.h"
#include "identune/analysis/transfer_function.h"
#include "identune/ident/excitation.h"
#include "identune/ident/io_data.h"
#include "identune/ident/process_fit.h"
#include "model_structures.h"
#include "white_noise.h"

namespace identune::ident {
namespace {

// ---- the new structure: the one place it touches ------------------------------------------

/// A second-order underdamped plant with a zero,
///   K (Tz s + 1) e^(-theta s) / (s^2/wn^2 + 2 zeta s/wn + 1),
/// in its textbook parameters; raw [K, ln wn, ln zeta, theta / Ts, Tz]. Simulated as the
/// canonical form of s^2 + 2 zeta wn s + wn^2 with y = b0 x2 + b1 x1, b0 = K wn^2,
/// b1 = b0 Tz (the model_structures.h kernel). Started from a P2D fit of the same data (its
/// Lower): its poles, with the zero at 0, at half its slowest time constant, and in the
/// right half plane at theta/2 with theta/2 left as deadtime, like P2DZ's guesses.
struct UnderdampedWithZero : structures::StartHooks,
                             structures::ContinuousDelay,
                             structures::HeldLevelStart {
  using Lower = structures::SecondOrderLag;
  static constexpr int kGain = 0;
  static constexpr int kNaturalFrequency = 1;  ///< ln wn
  static constexpr int kDamping = 2;           ///< ln zeta
  static constexpr int kDelaySamples = 3;
  static constexpr int kZeroTime = 4;  ///< Tz [s]
  static constexpr int kSize = 5;
  static constexpr std::array<std::string_view, 5> kNames = {"K", "wn", "zeta", "Tz", "delay_s"};
  static constexpr std::size_t kLiftedStartsKept = std::numeric_limits<std::size_t>::max();
  static constexpr std::array<int, 1> kGainTerms = {kZeroTime};

  template <typename T, typename Input, typename Sink>
  static void Simulate(const T* dynamics, const T& level, const T& offset, Input u,
                       std::size_t count, double Ts, Sink&& sink) {
    using std::exp;
    const T wn = exp(dynamics[kNaturalFrequency]);
    const std::array<T, 2> a = {2.0 * exp(dynamics[kDamping]) * wn, wn * wn};
    const T b0 = dynamics[kGain] * a[1];
    const T b1 = b0 * dynamics[kZeroTime];
    const auto zoh = analysis::DiscretizeAllPole<T, 2>(a, dynamics[kDelaySamples] * Ts, Ts);
    structures::SimulateCanonical<T, 2>(
        zoh, a, level, u, count,
        [&](std::size_t k, const std::array<T, 2>& x) { sink(k, b0 * x[1] + b1 * x[0] + offset); });
  }
  static std::vector<std::vector<double>> StartsFrom(const analysis::ProcessModel& lower,
                                                     double Ts) {
    const double a1 = lower.den()[1], a0 = lower.den()[2];
    const double theta = lower.theta();
    double slowest = 0.0;
    for (const auto& pole : lower.ToTransferFunction().Poles()) {
      slowest = std::max(slowest, 1.0 / std::max(std::abs(pole), 1e-12));
    }
    std::vector<std::vector<double>> starts;
    for (const auto [delay_s, Tz] : {std::array{theta, 0.0}, std::array{theta, 0.5 * slowest},
                                     std::array{0.5 * theta, -0.5 * theta}}) {
      starts.push_back({*lower.StaticGain(), 0.5 * std::log(a0),
                        std::log(a1 / (2.0 * std::sqrt(a0))), delay_s / Ts, Tz});
    }
    return starts;
  }
  /// wn up to w_max; zeta in [1e-3, 1e3].
  static std::vector<structures::Bound> Bounds(double w_max) {
    return {{kNaturalFrequency, -std::numeric_limits<double>::infinity(), std::log(w_max)},
            {kDamping, std::log(1e-3), std::log(1e3)}};
  }
  static analysis::ProcessModel Model(const double* dynamics, double Ts) {
    const double wn = std::exp(dynamics[kNaturalFrequency]);
    const double b0 = dynamics[kGain] * wn * wn;
    return analysis::ProcessModel::SecondOrderWithZero(b0 * dynamics[kZeroTime], b0,
                                                       2.0 * std::exp(dynamics[kDamping]) * wn,
                                                       wn * wn, dynamics[kDelaySamples] * Ts);
  }
  static structures::Reported Report(const double* dynamics, double Ts) {
    const double wn = std::exp(dynamics[kNaturalFrequency]);
    const double zeta = std::exp(dynamics[kDamping]);
    structures::Reported r{
        {dynamics[kGain], wn, zeta, dynamics[kZeroTime], dynamics[kDelaySamples] * Ts},
        Eigen::MatrixXd::Zero(kNames.size(), kSize)};
    r.jacobian(0, kGain) = 1.0;
    r.jacobian(1, kNaturalFrequency) = wn;
    r.jacobian(2, kDamping) = zeta;
    r.jacobian(3, kZeroTime) = 1.0;
    r.jacobian(4, kDelaySamples) = Ts;
    return r;
  }
};

// ---- the test -------------------------------------------------------------------------------

constexpr double kGainTruth = 2.0;
constexpr double kNaturalFrequencyTruth = 4.0;  // rad/s
constexpr double kDampingTruth = 0.3;
constexpr double kZeroTimeTruth = 0.5;  // s
constexpr double kDelayTruth = 0.15;    // s

// A lab's recording of the plant: multi-level steps from standstill (input and output 0
// before the record), the output read through a converter of resolution kQuantum, with
// coloured noise (white noise through a first-order low-pass, pole 0.9 per sample).
IoData UnderdampedRecording() {
  constexpr double kTs = 0.01;
  constexpr double kQuantum = 0.01;
  const std::vector<double> u =
      MultiLevelSteps({.Ts = kTs, .duration_s = 60.0, .hold_s = 3.0, .seed = 26});
  const double wn = kNaturalFrequencyTruth;
  const double b0 = kGainTruth * wn * wn;
  const analysis::TransferFunction g({b0 * kZeroTimeTruth, b0},
                                     {1.0, 2.0 * kDampingTruth * wn, wn * wn}, kDelayTruth);
  std::vector<double> y = analysis::Simulate(analysis::SampledPlant(g, kTs), u);
  const std::vector<double> white = testing::WhiteNoise(y.size(), 2612, 0.004);
  double coloured = 0.0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    coloured = 0.9 * coloured + white[k];
    y[k] = kQuantum * std::round((y[k] + coloured) / kQuantum);
  }
  return IoData::FromSamples(u, y, kTs);
}

TEST(StructureDefinedInATest, FitsAnUnderdampedPlantWithAZeroAndRecoversItsParameters) {
  const IoData data = UnderdampedRecording();
  ProcessFitOptions options;
  options.max_delay_s = 1.0;
  const ProcessFit fit = fitting::FitStructure<UnderdampedWithZero>({data}, options, {});
  ASSERT_TRUE(fit.IsSolutionUsable()) << fit.BriefReport();
  ASSERT_TRUE(fit.model.has_value());
  std::map<std::string, double> value;
  for (const auto& p : fit.parameters) value[p.name] = p.value;
  ASSERT_EQ(value.size(), 5U);
  // Tolerances: 1 % (K, wn), 2 % (zeta, Tz), a fifth of a sample (delay), ten times and more
  // the errors this record leaves (0.01 to 0.07 %, 0.04 ms). Not the fit's standard
  // deviations: they assume white noise, and the noise here is coloured.
  EXPECT_NEAR(value["K"], kGainTruth, 0.01 * kGainTruth);
  EXPECT_NEAR(value["wn"], kNaturalFrequencyTruth, 0.01 * kNaturalFrequencyTruth);
  EXPECT_NEAR(value["zeta"], kDampingTruth, 0.02 * kDampingTruth);
  EXPECT_NEAR(value["Tz"], kZeroTimeTruth, 0.02 * kZeroTimeTruth);
  EXPECT_NEAR(value["delay_s"], kDelayTruth, 0.002);
  // The model it reports is the plant's: complex poles at -zeta wn +- j wn sqrt(1 - zeta^2).
  const auto poles = fit.model->ToTransferFunction().Poles();
  ASSERT_EQ(poles.size(), 2U);
  EXPECT_NEAR(std::abs(poles[0].imag()),
              kNaturalFrequencyTruth * std::sqrt(1.0 - kDampingTruth * kDampingTruth), 0.04);
  for (const auto& p : fit.parameters) EXPECT_GT(p.stddev.value_or(0.0), 0.0) << p.name;
}

}  // namespace
}  // namespace identune::ident

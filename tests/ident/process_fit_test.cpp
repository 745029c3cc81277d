#include "identune/ident/process_fit.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>

#include "identune/analysis/discretization.h"
#include "identune/analysis/error.h"
#include "identune/analysis/simulation.h"
#include "identune/ident/excitation.h"
#include "identune/ident/fit_metrics.h"
#include "synthetic_recording.h"

namespace identune::ident {
namespace {

using analysis::TransferFunction;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

using testing::Record;

const TransferFunction kPaper({1778}, {1, 81.15, 1813}, 0.0188);

double Parameter(const ProcessFit& fit, const std::string& name) {
  for (const auto& p : fit.parameters) {
    if (p.name == name) return p.value;
  }
  ADD_FAILURE() << "no parameter " << name;
  return 0.0;
}

TEST(FitProcessModel, RecoversPaperModelExactlyWithoutNoise) {
  const IoData data = Record(kPaper, 0.001, 10.0, 0.0, 1);
  ProcessFitOptions options;
  options.order = 2;
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_TRUE(fit.converged) << fit.BriefReport() << " " << fit.message;
  EXPECT_NEAR(Parameter(fit, "b0") / 1778.0, 1.0, 1e-6);
  EXPECT_NEAR(Parameter(fit, "a1") / 81.15, 1.0, 1e-6);
  EXPECT_NEAR(Parameter(fit, "a0") / 1813.0, 1.0, 1e-6);
  EXPECT_NEAR(Parameter(fit, "delay_s") / 0.0188, 1.0, 1e-6);
  EXPECT_NEAR(fit.experiments[0].output_offset, 0.0, 1e-6);
}

TEST(FitProcessModel, RecoversPaperModelFromNoisyRecordStartingAtRest) {
  // 10^4 samples, noise sd 0.02, the input non-zero from the first sample.
  const IoData data = Record(kPaper, 0.001, 10.0, 0.02, 1);
  ASSERT_GT(data.u().front(), 0.5);
  ProcessFitOptions options;
  options.order = 2;
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_TRUE(fit.converged) << fit.BriefReport();
  const TransferFunction g = fit.model.ToTransferFunction();
  EXPECT_NEAR(*g.StaticGain() / *kPaper.StaticGain(), 1.0, 0.005);  // DC gain within 0.5 %
  const auto poles = g.Poles(), true_poles = kPaper.Poles();
  for (std::size_t i = 0; i < 2; ++i) {
    double nearest = 1e300;
    for (const auto& p : true_poles)
      nearest = std::min(nearest, std::abs(poles[i] - p) / std::abs(p));
    EXPECT_LT(nearest, 0.01) << "pole " << poles[i];  // poles within 1 %
  }
  EXPECT_NEAR(g.delay_s(), 0.0188, 0.0002);  // deadtime within 0.2 ms
  // Every parameter has a standard deviation, and the truth lies within a few of them.
  for (const auto& p : fit.parameters) ASSERT_TRUE(p.stddev.has_value()) << p.name;
  EXPECT_NEAR(Parameter(fit, "delay_s"), 0.0188, 5 * fit.parameters.back().stddev.value());
}

TEST(FitProcessModel, RecoversModelFromRecordStartingAtSteadyState) {
  const IoData data = Record(kPaper, 0.001, 10.0, 0.0, 4, /*steady_start=*/true);
  ProcessFitOptions options;
  options.order = 2;
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_TRUE(fit.converged) << fit.BriefReport();
  EXPECT_NEAR(Parameter(fit, "a0") / 1813.0, 1.0, 1e-6);
  EXPECT_NEAR(Parameter(fit, "delay_s") / 0.0188, 1.0, 1e-6);
  EXPECT_NEAR(fit.experiments[0].initial_input_level, data.u().front(), 1e-6);
}

TEST(FitProcessModel, RecoversDeadtimeOf237HundredthsOfASample) {
  const double Ts = 0.01;
  const TransferFunction g({2.0}, {0.1, 1.0}, 2.37 * Ts);
  const IoData data = Record(g, Ts, 20.0, 0.0, 2);
  ProcessFitOptions options;
  options.order = 1;
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_TRUE(fit.converged) << fit.BriefReport();
  EXPECT_NEAR(fit.model.theta() / Ts, 2.37, 0.05);
  EXPECT_NEAR(Parameter(fit, "K"), 2.0, 1e-6);
  EXPECT_NEAR(Parameter(fit, "tau"), 0.1, 1e-6);
}

TEST(FitProcessModel, OutputOffsetDoesNotChangeTheDynamics) {
  const IoData plain = Record(kPaper, 0.001, 5.0, 0.02, 3);
  const IoData shifted = Record(kPaper, 0.001, 5.0, 0.02, 3, false, 7.5);
  ProcessFitOptions options;
  options.order = 2;
  const ProcessFit a = FitProcessModel({plain}, options);
  const ProcessFit b = FitProcessModel({shifted}, options);
  for (std::size_t i = 0; i < a.parameters.size(); ++i) {
    EXPECT_NEAR(a.parameters[i].value, b.parameters[i].value,
                1e-5 * std::abs(a.parameters[i].value))
        << a.parameters[i].name;
  }
  EXPECT_NEAR(b.experiments[0].output_offset - a.experiments[0].output_offset, 7.5, 1e-6);
}

TEST(FitProcessModel, FitsTwoExperimentsWithDifferentOffsetsJointly) {
  const IoData first = Record(kPaper, 0.001, 4.0, 0.0, 5, false, 1.0);
  const IoData second = Record(kPaper, 0.001, 4.0, 0.0, 6, true, -2.0);
  ProcessFitOptions options;
  options.order = 2;
  const ProcessFit fit = FitProcessModel({first, second}, options);
  ASSERT_TRUE(fit.converged) << fit.BriefReport();
  ASSERT_EQ(fit.experiments.size(), 2u) << fit.BriefReport();
  EXPECT_NEAR(fit.experiments[0].output_offset, 1.0, 1e-6);
  EXPECT_NEAR(fit.experiments[1].output_offset, -2.0, 1e-6);
  EXPECT_NEAR(Parameter(fit, "a0") / 1813.0, 1.0, 1e-6);
  EXPECT_NEAR(Parameter(fit, "delay_s") / 0.0188, 1.0, 1e-6);
}

TEST(FitProcessModel, SimulatedFitReproducesTheRecording) {
  const IoData data = Record(kPaper, 0.001, 5.0, 0.0, 7, false, 0.3);
  ProcessFitOptions options;
  options.order = 2;
  const ProcessFit fit = FitProcessModel({data}, options);
  EXPECT_GT(FitPercent(data.y(), SimulateFit(fit, 0, data)), 99.999);
}

TEST(FitProcessModel, HuberLossResistsOutliersThatBiasPlainLeastSquares) {
  // Every 50th sample of a noisy first-order recording is hit by a +3 spike (2 % outliers).
  const TransferFunction g({2.0}, {0.05, 1.0}, 0.01);
  const IoData clean = Record(g, 0.001, 6.0, 0.01, 8);
  std::vector<double> y = clean.y();
  for (std::size_t k = 0; k < y.size(); k += 50) y[k] += 3.0;
  const IoData spiky = IoData::FromSamples(clean.u(), y, 0.001);
  ProcessFitOptions options;
  options.order = 1;
  const ProcessFit plain = FitProcessModel({spiky}, options);
  options.loss = RobustLoss::kHuber;
  options.loss_scale = 0.03;
  const ProcessFit robust = FitProcessModel({spiky}, options);
  // The spikes add a mean of 0.06 to the output: plain least squares puts it in the offset.
  EXPECT_NEAR(plain.experiments[0].output_offset, 0.06, 0.01);
  EXPECT_NEAR(robust.experiments[0].output_offset, 0.0, 0.005);
  EXPECT_NEAR(Parameter(robust, "K"), 2.0, 0.005);
  EXPECT_NEAR(Parameter(robust, "tau"), 0.05, 0.0005);
}

TEST(FitProcessModel, FixedRestHypothesisKeepsTheLevelAtZero) {
  const IoData data = Record(kPaper, 0.001, 4.0, 0.0, 9);
  ProcessFitOptions options;
  options.initial = InitialCondition::kRest;
  const ProcessFit fit = FitProcessModel({data}, options);
  EXPECT_EQ(fit.experiments[0].initial_input_level, 0.0);
  EXPECT_FALSE(fit.experiments[0].initial_input_level_stddev.has_value());
  EXPECT_EQ(fit.experiments[0].initial, InitialCondition::kRest);
  EXPECT_NEAR(Parameter(fit, "a0") / 1813.0, 1.0, 1e-6);
}

TEST(FitProcessModel, StandardDeviationsMatchAnIndependentGaussNewtonCovariance) {
  // sd = sqrt(diag((J^T J)^-1) SSR/(N - p)) with J by central differences of the simulated
  // output with respect to K, tau, theta, offset and initial level (an independent path:
  // SimulateFit and SampledPlant, not the solver's dual numbers).
  const TransferFunction g({2.0}, {0.05, 1.0}, 0.0123);
  const IoData data = Record(g, 0.001, 3.0, 0.02, 11);
  ProcessFitOptions options;
  options.order = 1;
  options.initial = InitialCondition::kEstimate;
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_EQ(fit.experiments[0].initial, InitialCondition::kEstimate) << fit.initial_condition_note;
  const double K = Parameter(fit, "K"), tau = Parameter(fit, "tau"), theta = fit.model.theta();
  const double offset = fit.experiments[0].output_offset;
  const double level = fit.experiments[0].initial_input_level;
  auto simulate = [&](const std::array<double, 5>& p) {
    ProcessFit probe = fit;
    probe.model = analysis::ProcessModel::FirstOrder(p[0], p[1], p[2]);
    probe.experiments[0].output_offset = p[3];
    probe.experiments[0].initial_input_level = p[4];
    return SimulateFit(probe, 0, data);
  };
  const std::array<double, 5> at = {K, tau, theta, offset, level};
  const std::array<double, 5> step = {1e-6, 1e-8, 1e-8, 1e-6, 1e-6};
  Eigen::MatrixXd J(static_cast<Eigen::Index>(data.size()), 5);
  for (int j = 0; j < 5; ++j) {
    std::array<double, 5> plus = at, minus = at;
    plus[j] += step[j];
    minus[j] -= step[j];
    const auto yp = simulate(plus), ym = simulate(minus);
    for (std::size_t k = 0; k < data.size(); ++k)
      J(static_cast<Eigen::Index>(k), j) = (yp[k] - ym[k]) / (2 * step[j]);
  }
  const double variance = fit.sum_squared_residuals / static_cast<double>(data.size() - 5);
  const Eigen::MatrixXd covariance = (J.transpose() * J).inverse() * variance;
  EXPECT_NEAR(*fit.parameters[0].stddev / std::sqrt(covariance(0, 0)), 1.0, 0.02);  // K
  EXPECT_NEAR(*fit.parameters[1].stddev / std::sqrt(covariance(1, 1)), 1.0, 0.02);  // tau
  EXPECT_NEAR(*fit.parameters[2].stddev / std::sqrt(covariance(2, 2)), 1.0, 0.02);  // theta
  EXPECT_NEAR(*fit.experiments[0].output_offset_stddev / std::sqrt(covariance(3, 3)), 1.0, 0.02);
}

TEST(FitProcessModel, SameDataGiveBitIdenticalModels) {
  const IoData data = Record(kPaper, 0.001, 5.0, 0.02, 12);
  ProcessFitOptions options;
  options.order = 2;
  const ProcessFit a = FitProcessModel({data}, options);
  const ProcessFit b = FitProcessModel({data}, options);
  ASSERT_EQ(a.parameters.size(), b.parameters.size());
  for (std::size_t i = 0; i < a.parameters.size(); ++i) {
    EXPECT_EQ(a.parameters[i].value, b.parameters[i].value) << a.parameters[i].name;
    EXPECT_EQ(a.parameters[i].stddev, b.parameters[i].stddev) << a.parameters[i].name;
  }
  EXPECT_EQ(a.experiments[0].output_offset, b.experiments[0].output_offset);
}

TEST(FitProcessModel, IllConditionedThirdOrderOnFirstOrderDataIsFiniteAndShowsIt) {
  // First-order data (K 2, tau 0.05 s, theta 0.01 s) fitted with order 3: two of the three
  // poles have nothing to explain. Every number must be finite, the covariance must show
  // the redundancy (huge or absent standard deviations) rather than hide it, and the static
  // gain, which the data do determine, must still be right.
  const IoData data = Record(TransferFunction({2.0}, {0.05, 1.0}, 0.01), 0.001, 4.0, 0.01, 3);
  ProcessFitOptions options;
  options.order = 3;
  const ProcessFit fit = FitProcessModel({data}, options);
  bool ill_conditioned = false;
  for (const auto& p : fit.parameters) {
    EXPECT_TRUE(std::isfinite(p.value)) << p.name;
    if (p.stddev) {
      EXPECT_TRUE(std::isfinite(*p.stddev)) << p.name;
      ill_conditioned = ill_conditioned || *p.stddev > 0.1 * std::abs(p.value);
    } else {
      ill_conditioned = true;  // rank deficient: no covariance, reported as absent
    }
  }
  EXPECT_TRUE(ill_conditioned);
  // The static gain is still well determined.
  EXPECT_NEAR(*fit.model.StaticGain(), 2.0, 0.02);
}

TEST(FitProcessModel, RejectsAnInputThatNeverChanges) {
  const IoData data =
      IoData::FromSamples(std::vector<double>(100, 2.0), std::vector<double>(100, 1.0), 0.01);
  EXPECT_THAT([&] { FitProcessModel({data}, {}); },
              ThrowsMessage<InvalidInput>(HasSubstr("the input never changes")));
}

TEST(FitProcessModel, RejectsRecordShorterThanTheDeadtimeScan) {
  const IoData data =
      IoData::FromSamples({0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1}, std::vector<double>(12, 0.5), 0.01);
  ProcessFitOptions options;
  options.max_delay_s = 0.1;
  EXPECT_THAT([&] { FitProcessModel({data}, options); },
              ThrowsMessage<InvalidInput>(HasSubstr("too short for a deadtime scan")));
}

}  // namespace
}  // namespace identune::ident

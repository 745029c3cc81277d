#include "identune/ident/process_fit.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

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

double ParameterValue(const ProcessFit& fit, const std::string& name) {
  for (const auto& p : fit.parameters) {
    if (p.name == name) return p.value;
  }
  ADD_FAILURE() << "no parameter " << name;
  return 0.0;
}

// (J^T J)^-1 of a first-order fit, J by central differences of the simulated output with
// respect to K, tau, theta, offset and initial level (an independent path: SimulateFit and
// SampledPlant, not the solver's dual numbers).
Eigen::MatrixXd IndependentInverseNormalMatrix(const ProcessFit& fit, const IoData& data) {
  const std::array<double, 5> at = {ParameterValue(fit, "K"), ParameterValue(fit, "tau"),
                                    fit.model->theta(), fit.experiments[0].output_offset,
                                    fit.experiments[0].initial_input_level};
  auto simulate = [&](const std::array<double, 5>& p) {
    ProcessFit probe = fit;
    probe.model = analysis::ProcessModel::FirstOrder(p[0], p[1], p[2]);
    probe.experiments[0].output_offset = p[3];
    probe.experiments[0].initial_input_level = p[4];
    return SimulateFit(probe, 0, data);
  };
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
  return (J.transpose() * J).inverse();
}

TEST(FitProcessModel, RecoversPaperModelExactlyWithoutNoise) {
  const IoData data = Record(kPaper, 0.001, 10.0, 0.0, 1);
  ProcessFitOptions options;
  options.structure = {2, false, false};
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_EQ(fit.termination, FitTermination::kConvergence)
      << fit.BriefReport() << " " << fit.message;
  EXPECT_NEAR(ParameterValue(fit, "b0") / 1778.0, 1.0, 1e-6);
  EXPECT_NEAR(ParameterValue(fit, "a1") / 81.15, 1.0, 1e-6);
  EXPECT_NEAR(ParameterValue(fit, "a0") / 1813.0, 1.0, 1e-6);
  EXPECT_NEAR(ParameterValue(fit, "delay_s") / 0.0188, 1.0, 1e-6);
  EXPECT_NEAR(fit.experiments[0].output_offset, 0.0, 1e-6);
}

TEST(FitProcessModel, RecoversPaperModelFromNoisyRecordStartingAtRest) {
  // 10^4 samples, noise sd 0.02, the input non-zero from the first sample.
  const IoData data = Record(kPaper, 0.001, 10.0, 0.02, 1);
  ASSERT_GT(data.u().front(), 0.5);
  ProcessFitOptions options;
  options.structure = {2, false, false};
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_EQ(fit.termination, FitTermination::kConvergence) << fit.BriefReport();
  const TransferFunction g = fit.model->ToTransferFunction();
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
  EXPECT_NEAR(ParameterValue(fit, "delay_s"), 0.0188, 5 * fit.parameters.back().stddev.value());
}

TEST(FitProcessModel, FindsADeadtimeAtATenthOfTheRecordWithTheDefaultRange) {
  // theta = 1.0237 s in a 10 s record at 1 ms: 1024 of the 2000 samples the default range
  // [0, 20 %] holds, far beyond the 200 delays scored on one level, so the coarse-to-fine
  // search does the work; the fractional deadtime and the poles come out as with a short
  // one.
  const TransferFunction g({1778.0}, {1.0, 81.15, 1813.0}, 1.0237);
  const IoData data = Record(g, 0.001, 10.0, 0.02, 31);
  ProcessFitOptions options;
  options.structure = {2, false, false};
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_EQ(fit.termination, FitTermination::kConvergence) << fit.BriefReport();
  EXPECT_NEAR(fit.max_delay_s, 0.2 * 10001 * 0.001, 1e-12);
  EXPECT_NEAR(ParameterValue(fit, "delay_s"), 1.0237, 0.0005);  // within half a sample
  EXPECT_NEAR(*fit.model->ToTransferFunction().StaticGain() / *g.StaticGain(), 1.0, 0.01);
  EXPECT_NEAR(ParameterValue(fit, "a0") / 1813.0, 1.0, 0.05);
}

TEST(FitProcessModel, TheCoarseToFineSearchFindsWhatTheWholeScanFinds) {
  // The same record fitted with a range the scan covers delay by delay (0.2 s, 200
  // samples) and with the default 2 s, searched coarse to fine: the same optimum.
  const IoData data = Record(kPaper, 0.001, 10.0, 0.02, 32);
  ProcessFitOptions options;
  options.structure = {2, false, false};
  options.max_delay_s = 0.2;
  const ProcessFit whole = FitProcessModel({data}, options);
  options.max_delay_s.reset();
  const ProcessFit pyramid = FitProcessModel({data}, options);
  ASSERT_TRUE(whole.model && pyramid.model);
  for (const char* name : {"b0", "a1", "a0", "delay_s"}) {
    EXPECT_NEAR(ParameterValue(pyramid, name) / ParameterValue(whole, name), 1.0, 1e-6) << name;
  }
}

TEST(FitProcessModel, FindsAnIntegratorsFarDeadtime) {
  // P0DI with theta = 0.8 s in an 8 s record (10 %): the differenced-output scan, coarse
  // to fine.
  const double K = 1.5, theta = 0.8004, u0 = 0.3;
  const TransferFunction g({K}, {1.0, 0.0}, theta);
  const IoData data =
      testing::RecordMapped(g, {u0, std::nullopt}, 0.001, 8.0, 0.002, 33, 0.0, 0.2, -2.0, 2.0);
  ProcessFitOptions options;
  options.structure = {0, false, true};  // P0DI
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_EQ(fit.termination, FitTermination::kConvergence) << fit.BriefReport();
  EXPECT_NEAR(ParameterValue(fit, "delay_s"), theta, 0.0005);
  EXPECT_NEAR(ParameterValue(fit, "K") / K, 1.0, 0.005);
  EXPECT_NEAR(ParameterValue(fit, "u0"), u0, 0.005);
}

TEST(FitProcessModel, ALongRecordIsPolishedStreamedToTheSameOptimumAndCovariance) {
  // 60 000 samples: the starts are refined on the first 5000 by Ceres, the whole record by
  // the streamed Levenberg-Marquardt. The optimum is the truth within the noise, and the
  // standard deviations have their asymptotic size: they scale as 1/sqrt(N), so they are
  // those of a 6000-sample fit (solved by Ceres throughout) over sqrt(10), within the
  // spread of a random input's information.
  const IoData data = Record(kPaper, 0.001, 60.0, 0.02, 34);
  ProcessFitOptions options;
  options.structure = {2, false, false};
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_EQ(fit.termination, FitTermination::kConvergence) << fit.BriefReport();
  EXPECT_NEAR(ParameterValue(fit, "a0") / 1813.0, 1.0, 0.005);
  EXPECT_NEAR(ParameterValue(fit, "delay_s"), 0.0188, 0.0001);
  FitRequest prefix;
  prefix.estimation_samples = 6000;
  const ProcessFit short_fit = FitProcessModel({data}, options, prefix);
  ASSERT_TRUE(short_fit.model.has_value());
  for (std::size_t i = 0; i < fit.parameters.size(); ++i) {
    const auto& p = fit.parameters[i];
    if (!p.stddev || !short_fit.parameters[i].stddev) continue;
    const double ratio = *short_fit.parameters[i].stddev / *p.stddev;
    EXPECT_NEAR(ratio / std::sqrt(10.0), 1.0, 0.35) << p.name;
  }
  EXPECT_LT(std::abs(ParameterValue(fit, "delay_s") - 0.0188),
            4.0 * fit.parameters.back().stddev.value());
}

TEST(FitProcessModel, RecoversModelFromRecordStartingAtSteadyState) {
  const IoData data = Record(kPaper, 0.001, 10.0, 0.0, 4, /*steady_start=*/true);
  ProcessFitOptions options;
  options.structure = {2, false, false};
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_EQ(fit.termination, FitTermination::kConvergence) << fit.BriefReport();
  EXPECT_NEAR(ParameterValue(fit, "a0") / 1813.0, 1.0, 1e-6);
  EXPECT_NEAR(ParameterValue(fit, "delay_s") / 0.0188, 1.0, 1e-6);
  EXPECT_NEAR(fit.experiments[0].initial_input_level, data.u().front(), 1e-6);
}

TEST(FitProcessModel, RecoversDeadtimeOf237HundredthsOfASample) {
  const double Ts = 0.01;
  const TransferFunction g({2.0}, {0.1, 1.0}, 2.37 * Ts);
  const IoData data = Record(g, Ts, 20.0, 0.0, 2);
  ProcessFitOptions options;
  options.structure = {1, false, false};
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_EQ(fit.termination, FitTermination::kConvergence) << fit.BriefReport();
  EXPECT_NEAR(fit.model->theta() / Ts, 2.37, 0.05);
  EXPECT_NEAR(ParameterValue(fit, "K"), 2.0, 1e-6);
  EXPECT_NEAR(ParameterValue(fit, "tau"), 0.1, 1e-6);
}

TEST(FitProcessModel, OutputOffsetDoesNotChangeTheDynamics) {
  const IoData plain = Record(kPaper, 0.001, 5.0, 0.02, 3);
  const IoData shifted = Record(kPaper, 0.001, 5.0, 0.02, 3, false, 7.5);
  ProcessFitOptions options;
  options.structure = {2, false, false};
  const ProcessFit a = FitProcessModel({plain}, options);
  const ProcessFit b = FitProcessModel({shifted}, options);
  ASSERT_EQ(a.parameters.size(), 4u);
  ASSERT_EQ(b.parameters.size(), 4u);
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
  options.structure = {2, false, false};
  const ProcessFit fit = FitProcessModel({first, second}, options);
  ASSERT_EQ(fit.termination, FitTermination::kConvergence) << fit.BriefReport();
  ASSERT_EQ(fit.experiments.size(), 2u) << fit.BriefReport();
  EXPECT_NEAR(fit.experiments[0].output_offset, 1.0, 1e-6);
  EXPECT_NEAR(fit.experiments[1].output_offset, -2.0, 1e-6);
  EXPECT_NEAR(ParameterValue(fit, "a0") / 1813.0, 1.0, 1e-6);
  EXPECT_NEAR(ParameterValue(fit, "delay_s") / 0.0188, 1.0, 1e-6);
}

TEST(FitProcessModel, SimulatedFitReproducesTheRecording) {
  const IoData data = Record(kPaper, 0.001, 5.0, 0.0, 7, false, 0.3);
  ProcessFitOptions options;
  options.structure = {2, false, false};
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
  options.structure = {1, false, false};
  const ProcessFit plain = FitProcessModel({spiky}, options);
  options.loss = RobustLoss::kHuber;
  options.loss_scale = 0.03;
  const ProcessFit robust = FitProcessModel({spiky}, options);
  // The spikes add a mean of 0.06 to the output: plain least squares puts it in the offset.
  EXPECT_NEAR(plain.experiments[0].output_offset, 0.06, 0.01);
  EXPECT_NEAR(robust.experiments[0].output_offset, 0.0, 0.005);
  EXPECT_NEAR(ParameterValue(robust, "K"), 2.0, 0.005);
  EXPECT_NEAR(ParameterValue(robust, "tau"), 0.05, 0.0005);
}

TEST(FitProcessModel, FixedRestHypothesisKeepsTheLevelAtZero) {
  const IoData data = Record(kPaper, 0.001, 4.0, 0.0, 9);
  ProcessFitOptions options;
  options.initial = InitialCondition::kRest;
  const ProcessFit fit = FitProcessModel({data}, options);
  EXPECT_EQ(fit.experiments[0].initial_input_level, 0.0);
  EXPECT_FALSE(fit.experiments[0].initial_input_level_stddev.has_value());
  EXPECT_EQ(fit.experiments[0].initial, InitialCondition::kRest);
  EXPECT_NEAR(ParameterValue(fit, "a0") / 1813.0, 1.0, 1e-6);
}

TEST(FitProcessModel, StandardDeviationsMatchAnIndependentGaussNewtonCovariance) {
  // sd = sqrt(diag((J^T J)^-1) SSR/(N - p)), J independent (IndependentInverseNormalMatrix).
  const TransferFunction g({2.0}, {0.05, 1.0}, 0.0123);
  // From the steady state of a level far from the first input, so that the pre-record
  // level is estimated (from rest, 'rest' is chosen: the level must pay for itself by BIC).
  ExcitationOptions excitation;
  excitation.duration_s = 3.0;
  excitation.seed = 11;
  const std::vector<double> u = MultiLevelSteps(excitation);
  const analysis::SampledPlant plant(g, 0.001);
  const double level = u.front() > 2.5 ? 0.5 : 4.5;
  std::vector<double> y =
      analysis::Simulate(plant, u, {analysis::SteadyState(plant, level), level});
  AddGaussianNoise(y, 0.02, 11);
  const IoData data = IoData::FromSamples(u, y, 0.001);
  ProcessFitOptions options;
  options.structure = {1, false, false};
  options.initial = InitialCondition::kEstimate;
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_EQ(fit.experiments[0].initial, InitialCondition::kEstimate) << fit.initial_condition_note;
  const double variance = fit.sum_squared_residuals / static_cast<double>(data.size() - 5);
  const Eigen::MatrixXd covariance = IndependentInverseNormalMatrix(fit, data) * variance;
  EXPECT_NEAR(*fit.parameters[0].stddev / std::sqrt(covariance(0, 0)), 1.0, 0.02);  // K
  EXPECT_NEAR(*fit.parameters[1].stddev / std::sqrt(covariance(1, 1)), 1.0, 0.02);  // tau
  EXPECT_NEAR(*fit.parameters[2].stddev / std::sqrt(covariance(2, 2)), 1.0, 0.02);  // theta
  EXPECT_NEAR(*fit.experiments[0].output_offset_stddev / std::sqrt(covariance(3, 3)), 1.0, 0.02);
}

TEST(FitProcessModel, SameDataGiveBitIdenticalModels) {
  const IoData data = Record(kPaper, 0.001, 5.0, 0.02, 12);
  ProcessFitOptions options;
  options.structure = {2, false, false};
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
  options.structure = {3, false, false};
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_TRUE(fit.IsSolutionUsable()) << fit.BriefReport();
  ASSERT_EQ(fit.parameters.size(), 5u);
  bool ill_conditioned = false;
  for (const auto& p : fit.parameters) {
    EXPECT_TRUE(std::isfinite(p.value)) << p.name;
    if (p.stddev) {
      ill_conditioned = ill_conditioned || *p.stddev > 0.1 * std::abs(p.value);
    } else {
      ill_conditioned = true;  // rank deficient: no covariance, reported as absent
    }
  }
  EXPECT_TRUE(ill_conditioned);
  // The static gain is still well determined.
  EXPECT_NEAR(*fit.model->StaticGain(), 2.0, 0.02);
  if (!fit.covariance.empty()) {
    // ... and the full covariance knows it: b0 and a0 (indices 0 and 3) move together, so
    // the delta method on K = b0/a0, var K = g^T C g with g = (1/a0, -b0/a0^2), gives a
    // standard deviation of K far below what b0's and a0's own would give independently.
    const double b0 = fit.parameters[0].value, a0 = fit.parameters[3].value;
    const double g0 = 1.0 / a0, g3 = -b0 / (a0 * a0);
    const auto& C = fit.covariance;
    const double var_joint = g0 * g0 * C[0][0] + 2.0 * g0 * g3 * C[0][3] + g3 * g3 * C[3][3];
    const double var_independent = g0 * g0 * C[0][0] + g3 * g3 * C[3][3];
    EXPECT_LT(std::sqrt(std::max(var_joint, 0.0)), 0.02);  // K within the 1 % of the data
    EXPECT_LT(var_joint, 0.01 * var_independent);
  }
}

TEST(FitProcessModel, CovarianceOfGainAndTimeConstantMatchesTheIndependentGaussNewton) {
  // The off-diagonal of the reported covariance, against the same independent path as the
  // standard deviations above: corr(K, tau) from (J^T J)^-1, within 0.02.
  const TransferFunction g({2.0}, {0.05, 1.0}, 0.0123);
  const IoData data = Record(g, 0.001, 3.0, 0.02, 11);
  ProcessFitOptions options;
  options.structure = {1, false, false};
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_EQ(fit.covariance.size(), 3u);
  const Eigen::MatrixXd inverse = IndependentInverseNormalMatrix(fit, data);
  const double expected = inverse(0, 1) / std::sqrt(inverse(0, 0) * inverse(1, 1));
  const auto& C = fit.covariance;
  const double reported = C[0][1] / std::sqrt(C[0][0] * C[1][1]);
  EXPECT_NEAR(reported, expected, 0.02);
  EXPECT_NEAR(C[0][2] / std::sqrt(C[0][0] * C[2][2]),
              inverse(0, 2) / std::sqrt(inverse(0, 0) * inverse(2, 2)), 0.02);  // K, theta
  EXPECT_NEAR(C[0][1], C[1][0], 1e-12 * std::sqrt(C[0][0] * C[1][1]));
  EXPECT_NEAR(std::sqrt(C[0][0]) / *fit.parameters[0].stddev, 1.0, 1e-12);
}

TEST(FitProcessModel, AnOutputThatNeverChangesGivesNoModel) {
  // Nothing moves the output: every scanned start has a zero gain, none is usable.
  std::vector<double> u(200);
  for (std::size_t k = 0; k < u.size(); ++k) u[k] = static_cast<double>((k / 20) % 2);
  const IoData data = IoData::FromSamples(u, std::vector<double>(200, 0.5), 0.01);
  ProcessFitOptions options;
  options.structure = {1, false, false};
  const ProcessFit fit = FitProcessModel({data}, options);
  EXPECT_EQ(fit.termination, FitTermination::kNoStart);
  EXPECT_FALSE(fit.IsSolutionUsable());
  EXPECT_FALSE(fit.model.has_value());
  EXPECT_TRUE(fit.parameters.empty());
  EXPECT_THAT(fit.message, HasSubstr("no usable start"));
  EXPECT_THAT([&] { SimulateFit(fit, 0, data); },
              ThrowsMessage<InvalidInput>(HasSubstr("no model")));
}

TEST(FitProcessModel, ThreadCountDoesNotChangeTheResult) {
  const IoData data = Record(kPaper, 0.001, 3.0, 0.02, 13);
  ProcessFitOptions options{.structure = {2, false, false}};
  ASSERT_EQ(options.num_threads, 3);
  const ProcessFit three = FitProcessModel({data}, options);
  options.num_threads = 1;
  const ProcessFit one = FitProcessModel({data}, options);
  ASSERT_EQ(three.parameters.size(), one.parameters.size());
  for (std::size_t i = 0; i < one.parameters.size(); ++i) {
    EXPECT_EQ(three.parameters[i].value, one.parameters[i].value) << one.parameters[i].name;
  }
  EXPECT_EQ(three.iterations, one.iterations);
  options.num_threads = 0;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("num_threads"));
}

TEST(FitProcessModel, SeedsFromTheOrderBelowAndRefusesAnotherOrder) {
  const IoData data = Record(kPaper, 0.001, 4.0, 0.0, 14);
  ProcessFitOptions options;
  options.structure = {1, false, false};
  const ProcessFit first = FitProcessModel({data}, options);
  options.structure = {2, false, false};
  const ProcessFit second = FitProcessModel({data}, options, {.seed = &first});
  ASSERT_EQ(second.termination, FitTermination::kConvergence) << second.BriefReport();
  EXPECT_NEAR(ParameterValue(second, "a0") / 1813.0, 1.0, 1e-6);
  options.structure = {3, false, false};
  EXPECT_THAT(
      [&] { FitProcessModel({data}, options, {.seed = &first}); },
      ThrowsMessage<InvalidInput>(HasSubstr("a seed of order 1 cannot start a fit of order 3")));
  EXPECT_THAT([&] { FitProcessModel({data}, options, {.estimation_samples = 5}); },
              ThrowsMessage<InvalidInput>(HasSubstr("estimation samples 5 are fewer than 10")));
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

// ---------------------------------------------------------------------------------------
// Zero and integrating structures. Data come from analysis::Simulate of the generating
// transfer function on the mapped input (testing::RecordMapped), not from the fit's own
// simulation; the reference values are the generating parameters.

constexpr analysis::ProcessStructure kP1DZ{1, true, false}, kP2DZ{2, true, false},
    kP0DI{0, false, true}, kP1DI{1, false, true}, kP2DI{2, false, true};

const Parameter& Named(const ProcessFit& fit, const std::string& name) {
  for (const auto& p : fit.parameters) {
    if (p.name == name) return p;
  }
  static const Parameter kNone{};
  ADD_FAILURE() << "no parameter " << name;
  return kNone;
}

// |estimate - truth| within `tolerance` and within 4 reported standard deviations (a
// consistent stddev: a wrong one, too small, fails the second).
void ExpectRecovered(const ProcessFit& fit, const std::string& name, double truth,
                     double tolerance) {
  const Parameter& p = Named(fit, name);
  EXPECT_NEAR(p.value, truth, tolerance) << name;
  ASSERT_TRUE(p.stddev.has_value()) << name;
  EXPECT_LT(std::abs(p.value - truth), 4.0 * *p.stddev) << name << " stddev " << *p.stddev;
  EXPECT_LT(*p.stddev, tolerance) << name;  // the tolerance is not looser than the data allow
}

TEST(FitProcessModel, RecoversIntegratingDriveWithInputOffset) {
  // Voltage to position: 0.8 (m/s)/V, tau 50 ms, theta 12.5 ms (fractional at Ts 1 ms),
  // the drive holds still at u0 = 2.3 V; the position starts at 0.4 m.
  const double K = 0.8, tau = 0.05, theta = 0.0125, u0 = 2.3;
  const TransferFunction g({K / tau}, {1.0, 1.0 / tau, 0.0}, theta);
  const IoData data = testing::RecordMapped(g, {u0, std::nullopt}, 0.001, 10.0, 0.002, 21, 0.4);
  ProcessFitOptions options;
  options.structure = kP1DI;
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_EQ(fit.termination, FitTermination::kConvergence) << fit.BriefReport();
  ASSERT_EQ(fit.model->structure(), kP1DI);
  ExpectRecovered(fit, "K", K, 0.01 * K);
  ExpectRecovered(fit, "tau", tau, 0.05 * tau);
  ExpectRecovered(fit, "delay_s", theta, 0.001);
  ExpectRecovered(fit, "u0", u0, 0.01);
  EXPECT_DOUBLE_EQ(fit.model->input().offset, Named(fit, "u0").value);
  EXPECT_FALSE(fit.model->StaticGain().has_value());
  ASSERT_EQ(fit.covariance.size(), 4u);  // K, tau, delay_s, u0
  EXPECT_DOUBLE_EQ(fit.covariance[3][3], *Named(fit, "u0").stddev * *Named(fit, "u0").stddev);
  // The initial condition is the initial output, at rest with the input at u0.
  EXPECT_EQ(fit.experiments[0].initial, InitialCondition::kRest);
  EXPECT_DOUBLE_EQ(fit.experiments[0].initial_input_level, Named(fit, "u0").value);
  EXPECT_NEAR(fit.experiments[0].output_offset, 0.4, 0.005);
  EXPECT_THAT(fit.initial_condition_note, HasSubstr("integrating"));
  // SimulateFit applies the offset: its residual is the noise (sd 0.002).
  const std::vector<double> y = SimulateFit(fit, 0, data);
  double ssr = 0.0;
  for (std::size_t k = 0; k < y.size(); ++k) ssr += (y[k] - data.y()[k]) * (y[k] - data.y()[k]);
  EXPECT_NEAR(std::sqrt(ssr / static_cast<double>(y.size())), 0.002, 0.0002);
}

TEST(FitProcessModel, RecoversPureIntegratorAndItsInputOffset) {
  const double K = 1.5, theta = 0.02, u0 = -0.4;
  const TransferFunction g({K}, {1.0, 0.0}, theta);
  const IoData data =
      testing::RecordMapped(g, {u0, std::nullopt}, 0.001, 6.0, 0.002, 22, -1.0, 0.2, -3.0, 2.0);
  ProcessFitOptions options;
  options.structure = kP0DI;
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_EQ(fit.termination, FitTermination::kConvergence) << fit.BriefReport();
  ASSERT_EQ(fit.parameters.size(), 3u);  // K, delay_s, u0
  ExpectRecovered(fit, "K", K, 0.005 * K);
  ExpectRecovered(fit, "delay_s", theta, 0.0005);
  ExpectRecovered(fit, "u0", u0, 0.005);
}

TEST(FitProcessModel, RecoversZeroInEitherHalfPlane) {
  // Poles at -10 and -40 rad/s, the zero at -5 (lead) or +20 rad/s (non-minimum phase).
  for (const double Tz : {0.2, -0.05}) {
    const double b0 = 400.0, b1 = 400.0 * Tz;
    const TransferFunction g({b1, b0}, {1.0, 50.0, 400.0}, 0.0105);
    const IoData data = testing::RecordMapped(g, {}, 0.001, 8.0, 0.01, 23, 0.3);
    ProcessFitOptions options;
    options.structure = kP2DZ;
    const ProcessFit fit = FitProcessModel({data}, options);
    ASSERT_EQ(fit.termination, FitTermination::kConvergence) << fit.BriefReport();
    ASSERT_EQ(fit.model->structure(), kP2DZ);
    ExpectRecovered(fit, "b1", b1, 0.02 * std::abs(b1));
    ExpectRecovered(fit, "b0", b0, 0.02 * b0);
    ExpectRecovered(fit, "a1", 50.0, 0.02 * 50.0);
    ExpectRecovered(fit, "a0", 400.0, 0.02 * 400.0);
    ExpectRecovered(fit, "delay_s", 0.0105, 0.0005);
    const auto zeros = fit.model->ToTransferFunction().Zeros();
    ASSERT_EQ(zeros.size(), 1u);
    EXPECT_NEAR(zeros[0].real(), -1.0 / Tz, 0.05 / std::abs(Tz)) << "Tz " << Tz;
  }
}

TEST(FitProcessModel, RecoversBiproperFirstOrderWithZeroAndFractionalDelay) {
  // K (Tz s + 1)/(tau s + 1) e^(-theta s): the feedthrough K Tz/tau = 6 acts after 13.5 ms.
  // Sampled through a ZOH, a biproper first order with deadtime (d + eps) Ts is
  // (c0 + c1 z^-1)/(1 - a z^-1) z^-(d+1): three numbers for K, Tz, tau and eps, so within
  // one sample the fractional deadtime trades against Tz and is not identifiable (the
  // record fixes K, tau and the whole samples). What the data fix is asserted.
  const double K = 2.0, Tz = 0.3, tau = 0.1, theta = 0.0135, Ts = 0.001;
  const TransferFunction g({K * Tz / tau, K / tau}, {1.0, 1.0 / tau}, theta);
  const IoData noiseless = testing::RecordMapped(g, {}, Ts, 4.0, 0.0, 24, 0.0);
  ProcessFitOptions options;
  options.structure = kP1DZ;
  const ProcessFit exact = FitProcessModel({noiseless}, options);
  ASSERT_EQ(exact.termination, FitTermination::kConvergence) << exact.BriefReport();
  // Exact ZOH with the fractional deadtime: the noise-free record is matched to rounding.
  EXPECT_LT(exact.sum_squared_residuals, 1e-8);
  EXPECT_NEAR(Named(exact, "K").value / K, 1.0, 1e-6);
  EXPECT_NEAR(Named(exact, "tau").value / tau, 1.0, 1e-6);
  EXPECT_GT(Named(exact, "delay_s").value, 0.013 - 1e-9);  // the same whole samples
  EXPECT_LE(Named(exact, "delay_s").value, 0.014 + 1e-9);
  EXPECT_NEAR(*exact.model->Tz(), Tz, 0.01 * Tz);  // traded against up to half a sample

  // Known limitation: on a noisy record (sd 0.02, seed 25) this fit ends in a local
  // minimum of the deadtime (11.8 samples for 13.5); not asserted here.
}

TEST(FitProcessModel, SecondOrderIntegratorStartsFromTheFirstOrderOne) {
  // b0/(s (s^2 + a1 s + a0)), poles at -20 and -60 rad/s, from the P1DI fit as seed.
  const TransferFunction g({1200.0 * 0.5}, {1.0, 80.0, 1200.0, 0.0}, 0.01);
  const IoData data = testing::RecordMapped(g, {1.7, std::nullopt}, 0.001, 6.0, 0.001, 26, 0.0);
  ProcessFitOptions options;
  options.structure = kP1DI;
  const ProcessFit first = FitProcessModel({data}, options);
  ASSERT_TRUE(first.IsSolutionUsable()) << first.BriefReport();
  options.structure = kP2DI;
  const ProcessFit fit = FitProcessModel({data}, options, {.seed = &first});
  ASSERT_EQ(fit.termination, FitTermination::kConvergence) << fit.BriefReport();
  ExpectRecovered(fit, "b0", 600.0, 0.05 * 600.0);
  ExpectRecovered(fit, "a1", 80.0, 0.05 * 80.0);
  ExpectRecovered(fit, "a0", 1200.0, 0.05 * 1200.0);
  ExpectRecovered(fit, "u0", 1.7, 0.01);
  options.structure = kP1DZ;
  EXPECT_THAT([&] { FitProcessModel({data}, options, {.seed = &first}); },
              ThrowsMessage<InvalidInput>(HasSubstr("a P1DZ fit starts from a P1D fit")));
}

TEST(FitProcessModel, RefusesAnIntegratingFitOnAnOutputThatBarelyMoves) {
  // The input steps, the output is noise about a constant: no ramp to read K and u0 from.
  std::vector<double> u(2000);
  for (std::size_t k = 0; k < u.size(); ++k) u[k] = static_cast<double>((k / 200) % 2);
  std::vector<double> y(u.size(), 3.0);
  AddGaussianNoise(y, 0.01, 27);
  const IoData data = IoData::FromSamples(u, y, 0.01);
  ProcessFitOptions options;
  options.structure = kP1DI;
  EXPECT_THAT(
      [&] { FitProcessModel({data}, options); },
      ThrowsMessage<InvalidInput>(HasSubstr("too little motion to fit the integrating "
                                            "structure P1DI (ProcessFitOptions::structure)")));
  options.structure = {1, false, false};  // a lag may well fit a flat output
  EXPECT_NO_THROW(FitProcessModel({data}, options));
}

TEST(FitProcessModel, RefusesAStructureThatIsNotOneOfTheNine) {
  ProcessFitOptions options;
  options.structure = {0, false, false};  // P0D: no dynamics at all
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("ProcessFitOptions::structure: P0D is not a process-model structure"));
  options.structure = {1, true, true};  // a zero and an integrator together
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("P1DZI is not a process-model structure"));
}

// ---------------------------------------------------------------------------------------
// Dead zones (a Hammerstein model): a geared motor that does not move for |u| below about
// 2 V, speed in RPM at 10 ms, a staircase of random levels in [-9, 9] V held 1.5 s. The
// data come from analysis::Simulate of the linear part on dz(u) (RecordMapped); the
// reference values are the generating ones.

constexpr double kMotorK = 100.0, kMotorTau = 0.3, kMotorTheta = 0.03;  // RPM/V, s, s

IoData MotorRecording(const analysis::DeadZone& zone, std::uint64_t seed, double low = -9.0,
                      double high = 9.0) {
  const TransferFunction g({kMotorK / kMotorTau}, {1.0, 1.0 / kMotorTau}, kMotorTheta);
  return testing::RecordMapped(g, {0.0, zone}, 0.01, 150.0, 5.0, seed, 0.0, 1.5, low, high);
}

TEST(FitProcessModel, RecoversASymmetricDeadZoneWithTheMotorsDynamics) {
  const IoData data = MotorRecording({-2.0, 2.0}, 31);
  ProcessFitOptions options;
  options.structure = {1, false, false};
  options.deadzone = DeadZoneFit::kSymmetric;
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_EQ(fit.termination, FitTermination::kConvergence) << fit.BriefReport();
  ASSERT_TRUE(fit.model->input().deadzone.has_value());
  ExpectRecovered(fit, "K", kMotorK, 0.02 * kMotorK);
  ExpectRecovered(fit, "tau", kMotorTau, 0.05 * kMotorTau);
  ExpectRecovered(fit, "delay_s", kMotorTheta, 0.005);
  ExpectRecovered(fit, "c_hi", 2.0, 0.05);
  EXPECT_DOUBLE_EQ(Named(fit, "c_lo").value, -Named(fit, "c_hi").value);
  EXPECT_DOUBLE_EQ(fit.model->input().deadzone->upper, Named(fit, "c_hi").value);
  EXPECT_FALSE(fit.model->input().deadzone->assumed_symmetric);     // both sides seen
  ASSERT_EQ(fit.covariance.size(), 5u);                             // K, tau, delay_s, c_lo, c_hi
  EXPECT_NEAR(fit.covariance[3][4], -fit.covariance[4][4], 1e-12);  // c_lo = -c_hi
  EXPECT_THAT(fit.deadzone_note, HasSubstr("symmetric as asked"));
  // SimulateFit runs the recorded input through the zone: its residual is the noise (sd 5).
  const std::vector<double> y = SimulateFit(fit, 0, data);
  double ssr = 0.0;
  for (std::size_t k = 0; k < y.size(); ++k) ssr += (y[k] - data.y()[k]) * (y[k] - data.y()[k]);
  EXPECT_NEAR(std::sqrt(ssr / static_cast<double>(y.size())), 5.0, 0.25);
}

TEST(FitProcessModel, RecoversAnAsymmetricDeadZoneAndBothThresholds) {
  const IoData data = MotorRecording({-1.4, 2.6}, 32);
  ProcessFitOptions options;
  options.structure = {1, false, false};
  options.deadzone = DeadZoneFit::kAsymmetric;
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_EQ(fit.termination, FitTermination::kConvergence) << fit.BriefReport();
  ExpectRecovered(fit, "K", kMotorK, 0.02 * kMotorK);
  ExpectRecovered(fit, "tau", kMotorTau, 0.05 * kMotorTau);
  ExpectRecovered(fit, "delay_s", kMotorTheta, 0.005);
  ExpectRecovered(fit, "c_lo", -1.4, 0.05);
  ExpectRecovered(fit, "c_hi", 2.6, 0.05);
  EXPECT_FALSE(fit.model->input().deadzone->assumed_symmetric);
  EXPECT_THAT(fit.deadzone_note, HasSubstr("samples below it"));
}

TEST(FitProcessModel, ADeadZoneBehindASecondOrderLagIsRecovered) {
  const TransferFunction g({400.0}, {1.0, 14.0, 40.0}, 0.02);  // K 10, poles 4 and 10 rad/s
  const IoData data = testing::RecordMapped(g, {0.0, analysis::DeadZone{-1.0, 1.5}}, 0.01, 150.0,
                                            0.5, 33, 0.0, 1.5, -9.0, 9.0);
  ProcessFitOptions options;
  options.structure = {2, false, false};
  options.deadzone = DeadZoneFit::kAsymmetric;
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_EQ(fit.termination, FitTermination::kConvergence) << fit.BriefReport();
  ExpectRecovered(fit, "b0", 400.0, 0.03 * 400.0);
  ExpectRecovered(fit, "a0", 40.0, 0.03 * 40.0);
  ExpectRecovered(fit, "c_lo", -1.0, 0.05);
  ExpectRecovered(fit, "c_hi", 1.5, 0.05);
}

TEST(FitProcessModel, AOneSidedRecordGetsASymmetricZoneAndSaysSo) {
  // Only positive inputs: the lower threshold is never seen.
  const IoData data = MotorRecording({-2.0, 2.0}, 34, 0.0, 9.0);
  ProcessFitOptions options;
  options.structure = {1, false, false};
  options.deadzone = DeadZoneFit::kAsymmetric;
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_EQ(fit.termination, FitTermination::kConvergence) << fit.BriefReport();
  ASSERT_TRUE(fit.model->input().deadzone.has_value());
  const analysis::DeadZone& zone = *fit.model->input().deadzone;
  EXPECT_TRUE(zone.assumed_symmetric);
  EXPECT_DOUBLE_EQ(zone.lower, -zone.upper);
  ExpectRecovered(fit, "c_hi", 2.0, 0.05);
  ExpectRecovered(fit, "K", kMotorK, 0.02 * kMotorK);
  EXPECT_THAT(fit.deadzone_note, HasSubstr("never goes below 0"));
  EXPECT_THAT(fit.deadzone_note, HasSubstr("assumed symmetric (c_lo = -c_hi)"));
}

TEST(FitProcessModel, ADeadZoneFitRefusesALinearSeedOfAnotherStructure) {
  const IoData data = MotorRecording({-2.0, 2.0}, 35);
  ProcessFitOptions p2d;
  p2d.structure = {2, false, false};
  const ProcessFit seed = FitProcessModel({data}, p2d);
  ProcessFitOptions options;
  options.structure = {1, false, false};
  options.deadzone = DeadZoneFit::kSymmetric;
  EXPECT_THAT(
      [&] {
        FitProcessModel({data}, options, {std::nullopt, &seed});
      },
      ThrowsMessage<InvalidInput>(
          HasSubstr("P1D behind a dead zone starts from a linear P1D fit, not from a P2D")));
}

TEST(FitProcessModel, RecoversAnIntegratingDriveBehindADeadZoneAboutItsInputOffset) {
  // Voltage to position through stiction: K 0.8 (m/s)/V, tau 50 ms, theta 12 ms, not
  // moving for u in [-0.5, 1.4] V (u0 = 0.3 V, thresholds -0.8 and 1.1 about it); steps over
  // [-4, 4] V. The fit's u0 is the zone's centre, 0.45 V, and the zone +-0.95 V about it:
  // the same two edges.
  const double K = 0.8, tau = 0.05, theta = 0.012, u0 = 0.3;
  const TransferFunction g({K / tau}, {1.0, 1.0 / tau, 0.0}, theta);
  const IoData data = testing::RecordMapped(g, {u0, analysis::DeadZone{-0.8, 1.1}}, 0.001, 20.0,
                                            0.002, 37, 0.1, 0.25, -4.0, 4.0);
  ProcessFitOptions options;
  options.structure = kP1DI;
  options.deadzone = DeadZoneFit::kAsymmetric;
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_EQ(fit.termination, FitTermination::kConvergence) << fit.BriefReport();
  ExpectRecovered(fit, "K", K, 0.01 * K);
  ExpectRecovered(fit, "tau", tau, 0.05 * tau);
  ExpectRecovered(fit, "delay_s", theta, 0.001);
  ExpectRecovered(fit, "u0", 0.45, 0.01);
  ExpectRecovered(fit, "c_hi", 0.95, 0.01);
  EXPECT_DOUBLE_EQ(Named(fit, "c_lo").value, -Named(fit, "c_hi").value);
  const analysis::InputMap& map = fit.model->input();
  EXPECT_NEAR(map.offset + map.deadzone->lower, u0 - 0.8, 0.01);
  EXPECT_NEAR(map.offset + map.deadzone->upper, u0 + 1.1, 0.01);
  EXPECT_FALSE(map.deadzone->assumed_symmetric);
  EXPECT_THAT(fit.deadzone_note, HasSubstr("(its centre)"));
  EXPECT_DOUBLE_EQ(map.offset, Named(fit, "u0").value);
  EXPECT_DOUBLE_EQ(map.deadzone->upper, Named(fit, "c_hi").value);
  EXPECT_EQ(fit.experiments[0].initial, InitialCondition::kRest);
  EXPECT_DOUBLE_EQ(fit.experiments[0].initial_input_level, map.offset);
  // SimulateFit drives the model through dz(u - u0): its residual is the noise (sd 0.002).
  const std::vector<double> y = SimulateFit(fit, 0, data);
  double ssr = 0.0;
  for (std::size_t k = 0; k < y.size(); ++k) ssr += (y[k] - data.y()[k]) * (y[k] - data.y()[k]);
  EXPECT_NEAR(std::sqrt(ssr / static_cast<double>(y.size())), 0.002, 0.0002);
}

// The batch summary's columns (cli) come from here: its order is the summary's, which
// predates the function (a hand-kept list), so that summary.csv reads as before.
TEST(ProcessParameterNames, ListsEveryStructuresParametersOnceInTheSummaryOrder) {
  EXPECT_EQ(ProcessParameterNames(),
            (std::vector<std::string>{"K", "tau", "Tz", "b1", "b0", "a2", "a1", "a0", "delay_s",
                                      "u0", "c_lo", "c_hi"}));
}
}  // namespace
}  // namespace identune::ident

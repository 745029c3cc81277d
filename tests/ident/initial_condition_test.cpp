// The choice between the initial-condition hypotheses of FitProcessModel (estimate, rest,
// steady): the estimated pre-record level must pay for itself, and a record that starts
// visibly settled uses the fixed start.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <regex>
#include <string>

#include "identune/analysis/discretization.h"
#include "identune/analysis/simulation.h"
#include "identune/ident/excitation.h"
#include "identune/ident/process_fit.h"

namespace identune::ident {
namespace {

using analysis::TransferFunction;
using ::testing::HasSubstr;

// The SSR of a hypothesis as the note states it ("SSR estimate 1.2, rest 3.4, ...").
double NotedSsr(const std::string& note, const std::string& hypothesis) {
  std::smatch match;
  const std::regex pattern("(SSR |, )" + hypothesis + " ([-+0-9.e]+)");
  EXPECT_TRUE(std::regex_search(note, match, pattern)) << note;
  return match.size() > 2 ? std::stod(match[2].str()) : std::nan("");
}

// 3 s at rest (u = 0, y = 0 but noise), then a staircase 1, 2, ... 5, ... 1 V of 3 s holds
// at Ts = 10 ms, into K 2, tau 0.5 s, theta 50 ms, with an input dead zone of 0.8 V and a
// slow output drift that a linear model from rest cannot follow: the estimated level
// buys a lower SSR by bending the model's start.
IoData RestThenStaircase(double drift) {
  const double Ts = 0.01;
  std::vector<double> u(300, 0.0);
  for (const double level : {1.0, 2.0, 3.0, 4.0, 5.0, 4.0, 3.0, 2.0, 1.0}) {
    u.insert(u.end(), 300, level);
  }
  std::vector<double> v(u.size());
  for (std::size_t k = 0; k < u.size(); ++k) v[k] = std::max(0.0, u[k] - 0.8);
  const analysis::SampledPlant plant(TransferFunction({2.0}, {0.5, 1.0}, 0.05), Ts);
  std::vector<double> y = analysis::Simulate(plant, v);
  for (std::size_t k = 300; k < y.size(); ++k) {
    y[k] += drift * (1.0 - std::exp(-static_cast<double>(k - 300) * Ts / 8.0));
  }
  AddGaussianNoise(y, 0.02, 21);
  return IoData::FromSamples(u, y, Ts);
}

TEST(InitialCondition, ChoosesRestWhenTheRecordStartsVisiblyAtRest) {
  ProcessFitOptions options;
  options.structure = {1, false, false};
  const ProcessFit fit = FitProcessModel({RestThenStaircase(-1.5)}, options);
  ASSERT_TRUE(fit.IsSolutionUsable()) << fit.BriefReport();
  const std::string& note = fit.initial_condition_note;
  // The disturbance makes the estimate attractive on estimation SSR ...
  EXPECT_LT(NotedSsr(note, "estimate"), NotedSsr(note, "rest"));
  // ... but the record visibly starts at rest, so rest is used and the note says why.
  EXPECT_EQ(fit.experiments[0].initial, InitialCondition::kRest) << note;
  EXPECT_EQ(fit.experiments[0].initial_input_level, 0.0);
  EXPECT_THAT(note, HasSubstr("initial condition 'rest' used: the record starts settled"));
  EXPECT_THAT(note, HasSubstr("for the first 3 s"));
}

// A first-order plant from the steady state of `level` (not the first input's): the record
// starts in the middle of a transient.
IoData MidTransient(double level, double noise, std::uint64_t seed) {
  ExcitationOptions excitation;
  excitation.Ts = 0.001;
  excitation.duration_s = 4.0;
  excitation.seed = seed;
  const std::vector<double> u = MultiLevelSteps(excitation);
  const analysis::SampledPlant plant(TransferFunction({2.0}, {0.3, 1.0}, 0.01), 0.001);
  std::vector<double> y =
      analysis::Simulate(plant, u, {analysis::SteadyState(plant, level), level});
  AddGaussianNoise(y, noise, seed);
  return IoData::FromSamples(u, y, 0.001);
}

TEST(InitialCondition, EstimatesTheLevelWhenTheRecordStartsMidTransient) {
  ProcessFitOptions options;
  options.structure = {1, false, false};
  const IoData data = MidTransient(-1.0, 0.02, 22);
  const ProcessFit fit = FitProcessModel({data}, options);
  ASSERT_TRUE(fit.IsSolutionUsable()) << fit.BriefReport();
  EXPECT_EQ(fit.experiments[0].initial, InitialCondition::kEstimate) << fit.initial_condition_note;
  // The generating level within 5 % of the input range (0..5).
  EXPECT_NEAR(fit.experiments[0].initial_input_level, -1.0, 0.25);
  EXPECT_THAT(fit.initial_condition_note,
              HasSubstr("initial condition estimated: its BIC beats the fixed hypotheses'"));
}

TEST(InitialCondition, UsesTheFixedStartWhenTheEstimatedLevelDoesNotPayForItself) {
  // From rest, but the first input is not held long enough to show it (0.2 s holds, tau
  // 0.3 s): the estimate cannot win by more than noise, which BIC does not pay for.
  ProcessFitOptions options;
  options.structure = {1, false, false};
  const ProcessFit fit = FitProcessModel({MidTransient(0.0, 0.02, 23)}, options);
  ASSERT_TRUE(fit.IsSolutionUsable()) << fit.BriefReport();
  EXPECT_EQ(fit.experiments[0].initial, InitialCondition::kRest) << fit.initial_condition_note;
  EXPECT_THAT(fit.initial_condition_note,
              HasSubstr("the estimated level does not pay for its 1 parameter (BIC gain"));
}

// 10 s at 2.5 V, then 1 s holds of random levels in [0, 5] V, at Ts = 10 ms, into K 2,
// tau 0.2 s, theta 20 ms from rest, with an output disturbance
// 2 e^(-t/1 s) that no hypothesis models: the estimated level buys a much lower estimation
// SSR by reading the disturbance as a start from another level, with dynamics that then
// predict the rest of the record worse.
IoData HeldStartWithADecayingDisturbance() {
  const double Ts = 0.01;
  std::vector<double> u(1000, 2.5);
  ExcitationOptions excitation;
  excitation.Ts = Ts;
  excitation.duration_s = 50.0;
  excitation.hold_s = 1.0;
  excitation.seed = 4;
  const std::vector<double> steps = MultiLevelSteps(excitation);
  u.insert(u.end(), steps.begin(), steps.end());
  const analysis::SampledPlant plant(TransferFunction({10.0}, {1.0, 5.0}, 0.02), Ts);
  std::vector<double> y = analysis::Simulate(plant, u);
  AddGaussianNoise(y, 0.02, 3);
  for (std::size_t k = 0; k < y.size(); ++k) y[k] += 2.0 * std::exp(-static_cast<double>(k) * Ts);
  return IoData::FromSamples(u, y, Ts);
}

TEST(InitialCondition, TheEstimateMustAlsoPredictTheValidationData) {
  const IoData data = HeldStartWithADecayingDisturbance();
  ProcessFitOptions options;
  options.structure = {1, false, false};
  FitRequest request;
  request.estimation_samples = 4201;  // the last 1800 samples are validation data
  const ProcessFit fit = FitProcessModel({data}, options, request);
  ASSERT_TRUE(fit.IsSolutionUsable()) << fit.BriefReport();
  const std::string& note = fit.initial_condition_note;
  // The estimate pays for itself by BIC on the estimation part ...
  std::smatch estimation;
  ASSERT_TRUE(std::regex_search(
      note, estimation,
      std::regex("\\(SSR estimate ([-+0-9.e]+), rest ([-+0-9.e]+), steady ([-+0-9.e]+) on")))
      << note;
  const double fixed = std::min(std::stod(estimation[2].str()), std::stod(estimation[3].str()));
  EXPECT_GT(4201.0 * std::log(fixed / std::stod(estimation[1].str())), std::log(4201.0)) << note;
  // ... but predicts the validation part worse, so the fixed start is used.
  EXPECT_THAT(note, HasSubstr("the estimated level predicts the validation data worse"));
  EXPECT_NE(fit.experiments[0].initial, InitialCondition::kEstimate) << note;
  std::smatch match;
  ASSERT_TRUE(std::regex_search(
      note, match, std::regex("validation SSR estimate ([-+0-9.e]+), [a-z]+ ([-+0-9.e]+)")))
      << note;
  EXPECT_GT(std::stod(match[1].str()), std::stod(match[2].str()));
  // The fixed start keeps the plant's dynamics: tau within 2 % of 0.2 s.
  EXPECT_NEAR(*fit.model->tau(), 0.2, 0.004);
}

TEST(InitialCondition, ChoosesSteadyWhenTheRecordStartsSettledAwayFromZero) {
  // The first input (a level of the 0..5 steps) held 0.5 s from its own steady state,
  // longer than tau 0.3 s.
  const double Ts = 0.001;
  std::vector<double> u(500, 3.0);
  for (int i = 0; i < 8; ++i) u.insert(u.end(), 400, i % 2 == 0 ? 1.0 : 4.0);
  const analysis::SampledPlant plant(TransferFunction({2.0}, {0.3, 1.0}, 0.01), Ts);
  std::vector<double> y = analysis::Simulate(plant, u, {analysis::SteadyState(plant, 3.0), 3.0});
  AddGaussianNoise(y, 0.02, 24);
  ProcessFitOptions options;
  options.structure = {1, false, false};
  const ProcessFit fit = FitProcessModel({IoData::FromSamples(u, y, Ts)}, options);
  ASSERT_TRUE(fit.IsSolutionUsable()) << fit.BriefReport();
  EXPECT_EQ(fit.experiments[0].initial, InitialCondition::kSteady) << fit.initial_condition_note;
  EXPECT_THAT(fit.initial_condition_note, HasSubstr("initial condition 'steady' used"));
}

}  // namespace
}  // namespace identune::ident

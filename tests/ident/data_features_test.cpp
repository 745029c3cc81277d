#include "identune/ident/data_features.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "identune/analysis/discretization.h"
#include "identune/analysis/simulation.h"
#include "identune/ident/csv_reader.h"
#include "identune/ident/excitation.h"
#include "realistic_recording.h"
#include "support/real_recording.h"

namespace identune::ident {
namespace {

using analysis::TransferFunction;

constexpr double kStaircaseTs = 0.01;

// The 23 levels -8.8, -8.0, ... 8.8 V, each held 3 s at 10 ms, in a fixed scrambled order
// (index 7 i mod 23) so that every level is entered from far away.
std::vector<double> ScrambledStaircase() {
  std::vector<double> u;
  for (int i = 0; i < 23; ++i) u.insert(u.end(), 300, -8.8 + 0.8 * ((7 * i) % 23));
  return u;
}

// `g` driven by u through an optional symmetric dead zone of half-width `zone`, with
// seeded noise of 1 % of the noise-free output range.
IoData Staircase(const TransferFunction& g, double zone, std::uint64_t seed) {
  const std::vector<double> u = ScrambledStaircase();
  std::vector<double> v(u.size());
  for (std::size_t k = 0; k < u.size(); ++k) {
    v[k] = u[k] > zone ? u[k] - zone : u[k] < -zone ? u[k] + zone : 0.0;
  }
  std::vector<double> y = analysis::Simulate(analysis::SampledPlant(g, kStaircaseTs), v);
  const auto [lo, hi] = std::minmax_element(y.begin(), y.end());
  AddGaussianNoise(y, 0.01 * (*hi - *lo), seed);
  return IoData::FromSamples(u, y, kStaircaseTs);
}

const TransferFunction kFirstOrder({1.5}, {0.3, 1.0}, 0.05);

TEST(DetectFeatures, FindsASymmetricDeadZoneAndItsThresholds) {
  const DataFeatures f = DetectFeatures(Staircase(kFirstOrder, 2.0, 31));
  EXPECT_FALSE(f.integrating.shown);
  const DeadZoneEvidence& zone = f.dead_zone;
  ASSERT_TRUE(zone.shown);
  EXPECT_TRUE(zone.reaches_below);
  EXPECT_TRUE(zone.reaches_above);
  // The flat levels are those inside +-2 V: -1.6 .. 1.6.
  EXPECT_NEAR(zone.flat_input_min, -1.6, 1e-9);
  EXPECT_NEAR(zone.flat_input_max, 1.6, 1e-9);
  // Edges from the lines through the moving levels: within 0.1 V (an eighth of the level
  // spacing) of the generating +-2 V.
  ASSERT_TRUE(zone.lower && zone.upper);
  EXPECT_NEAR(*zone.lower, -2.0, 0.1);
  EXPECT_NEAR(*zone.upper, 2.0, 0.1);
  EXPECT_NEAR(zone.flat_output, 0.0, 0.05);  // 1 % of the range 18.6 is 0.19 per sample
}

TEST(DetectFeatures, ReportsOnlyTheSideOfADeadZoneThatTheRecordReaches) {
  // Only the levels up to 1.6 V: below the zone moves, above is never reached.
  const IoData full = Staircase(kFirstOrder, 2.0, 32);
  std::vector<double> u, y;
  for (std::size_t k = 0; k < full.size(); ++k) {
    if (full.u()[k] > 1.7) continue;
    u.push_back(full.u()[k]);
    y.push_back(full.y()[k]);
  }
  const DataFeatures f = DetectFeatures(IoData::FromSamples(u, y, kStaircaseTs));
  ASSERT_TRUE(f.dead_zone.shown);
  EXPECT_TRUE(f.dead_zone.reaches_below);
  EXPECT_FALSE(f.dead_zone.reaches_above);
  EXPECT_FALSE(f.dead_zone.upper.has_value());
  ASSERT_TRUE(f.dead_zone.lower);
  EXPECT_NEAR(*f.dead_zone.lower, -2.0, 0.1)
      << f.dead_zone.flat_input_min << ".." << f.dead_zone.flat_input_max << " y "
      << f.dead_zone.flat_output;
}

TEST(DetectFeatures, SeesAPositionSignalAsIntegrating) {
  // Position of a first-order velocity loop: 1.5 / (s (0.3 s + 1)).
  const DataFeatures f =
      DetectFeatures(Staircase(TransferFunction({1.5}, {0.3, 1.0, 0.0}, 0.05), 0.0, 33));
  EXPECT_TRUE(f.integrating.shown)
      << f.integrating.ramping_holds << " ramping, " << f.integrating.settled_holds << " settled";
  // Every level but 0 V ramps.
  EXPECT_GE(f.integrating.ramping_holds, 20u);
  EXPECT_FALSE(f.dead_zone.shown);
}

TEST(DetectFeatures, SeesAnIntegratorBehindADeadZoneAsIntegrating) {
  // The position behind the +-2 V zone: the 5 levels inside it hold still, 18 outside ramp
  // (those at +-2.4 V at 0.6 per s, which the 1 % noise may hide).
  const DataFeatures f =
      DetectFeatures(Staircase(TransferFunction({1.5}, {0.3, 1.0, 0.0}, 0.05), 2.0, 37));
  EXPECT_TRUE(f.integrating.shown);
  EXPECT_GE(f.integrating.ramping_holds, 16u);
  EXPECT_LE(f.integrating.ramping_holds, 18u);
}

TEST(DetectFeatures, DoesNotTakeASlowSelfRegulatingPlantForAnIntegrator) {
  // tau 5 s against 3 s holds: every hold looks like a ramp (its steps shrink only by
  // e^(-0.75/5) = 0.86), but the rates follow the output (r = (K u - y) / tau).
  const DataFeatures f =
      DetectFeatures(Staircase(TransferFunction({1.5}, {5.0, 1.0}, 0.05), 0.0, 36));
  EXPECT_GE(f.integrating.ramping_holds, 10u);
  EXPECT_FALSE(f.integrating.shown);
}

TEST(DetectFeatures, SeesNeitherInALinearFirstOrderPlant) {
  const DataFeatures f = DetectFeatures(Staircase(kFirstOrder, 0.0, 34));
  EXPECT_FALSE(f.integrating.shown);
  EXPECT_FALSE(f.dead_zone.shown);
  EXPECT_EQ(f.holds, 23u);
  EXPECT_EQ(f.integrating.settled_holds, 23u);
}

TEST(DetectFeatures, SeesNeitherInAQuantisedAprbsThatNeverEntersADeadZone) {
  // The MotoShield's kind of record: APRBS levels in 2.9 .. 4.7 V held 1.4 s at 20 ms,
  // 200 (rad/s)/V with tau 0.1 s, an encoder quantum of 22.44 rad/s, and 0 V at the end.
  ExcitationOptions excitation;
  excitation.Ts = 0.02;
  excitation.duration_s = 90.0;
  excitation.low = 2.9;
  excitation.high = 4.7;
  excitation.hold_s = 1.4;
  excitation.seed = 35;
  std::vector<double> u = MultiLevelSteps(excitation);
  u.insert(u.end(), 150, 0.0);
  std::vector<double> y = analysis::Simulate(
      analysis::SampledPlant(TransferFunction({200.0}, {0.1, 1.0}, 0.02), 0.02), u);
  AddGaussianNoise(y, 5.0, 35);
  for (double& v : y) v = 22.44 * std::round(v / 22.44);
  const DataFeatures f = DetectFeatures(IoData::FromSamples(u, y, 0.02));
  EXPECT_FALSE(f.integrating.shown);
  EXPECT_FALSE(f.dead_zone.shown) << f.dead_zone.flat_input_min << ".."
                                  << f.dead_zone.flat_input_max;
  EXPECT_GT(f.holds, 50u);
}

TEST(DetectFeatures, SeesNeitherInThePaperServoRecording) {
  const IoData data = ReadCsv(IDENTUNE_SOURCE_DIR "/datasets/paper-servo/data.csv", {});
  const DataFeatures f = DetectFeatures(data);
  EXPECT_FALSE(f.integrating.shown);
  EXPECT_FALSE(f.dead_zone.shown);
  EXPECT_GT(f.holds, 20u);
}

// Issue 25: the detectors describe what real drives record. Realistic recordings
// (tests/support/realistic_recording.h): the motor's zone is seen though its moving holds
// ripple (coloured, growing with speed); 40-sample holds of a stable plant, none settled,
// are not called integrating; a bounded position staircase and a closed-loop position
// record are.
TEST(DetectFeatures, DescribesRealisticDrivesAsTheyAre) {
  const auto features_of = [](const identune::testing::RealisticRecording& r) {
    return DetectFeatures(IoData::FromSamples(r.u, r.y, r.Ts));
  };
  const DataFeatures motor = features_of(identune::testing::DeadZoneMotor(3));
  EXPECT_TRUE(motor.dead_zone.shown);
  EXPECT_FALSE(motor.integrating.shown);
  // The edges between the last flat and the first moving held level on each side.
  ASSERT_TRUE(motor.dead_zone.upper.has_value());
  EXPECT_GT(*motor.dead_zone.upper, 1.5);
  EXPECT_LT(*motor.dead_zone.upper, 4.0);
  EXPECT_FALSE(features_of(identune::testing::ShortHoldStable(3)).integrating.shown);
  EXPECT_FALSE(features_of(identune::testing::LongHoldStable(3)).integrating.shown);
  EXPECT_FALSE(features_of(identune::testing::LongHoldStable(3)).dead_zone.shown);
  EXPECT_TRUE(features_of(identune::testing::PositionStaircase(3)).integrating.shown);
  EXPECT_TRUE(features_of(identune::testing::ClosedLoopPosition(3)).integrating.shown);
}

// The real geared motor (../shared/datasets/real/dcmotor-l298n-staircase: no motion for
// |u| <= 2 V, moving from 4 V on) shows its dead zone; the hair dryer none.
TEST(DetectFeatures, SeesTheDeadZoneOfTheRealMotorAndNoneInTheDryer) {
  const std::string motor = identune::testing::RealRecording("dcmotor-l298n-staircase");
  if (motor.empty()) IDENTUNE_MISSING_REAL_RECORDING("dcmotor-l298n-staircase");
  const DataFeatures m = DetectFeatures(ReadCsv(motor));
  EXPECT_TRUE(m.dead_zone.shown);
  EXPECT_FALSE(m.integrating.shown);
  ASSERT_TRUE(m.dead_zone.upper.has_value());
  EXPECT_GE(*m.dead_zone.upper, 2.0);
  EXPECT_LE(*m.dead_zone.upper, 4.0);
  ASSERT_TRUE(m.dead_zone.lower.has_value());
  EXPECT_LE(*m.dead_zone.lower, -2.0);
  EXPECT_GE(*m.dead_zone.lower, -4.0);
  const std::string dryer = identune::testing::RealRecording("daisy-dryer");
  if (dryer.empty()) IDENTUNE_MISSING_REAL_RECORDING("daisy-dryer");
  const DataFeatures d = DetectFeatures(ReadCsv(dryer));
  EXPECT_FALSE(d.dead_zone.shown);
  EXPECT_FALSE(d.integrating.shown);
}

}  // namespace
}  // namespace identune::ident

#include "identune/design/tracking_cost.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "identune/analysis/error.h"
#include "identune/design/closed_loop.h"
#include "identune/design/tuning_objective.h"

namespace identune::design {
namespace {

using analysis::TransferFunction;

// The tuner's objective must be SimulateClosedLoop's ISE bit for bit: the GA's best
// controller is re-simulated and exported, and its ISE must not change.
TEST(TrackingCost, IsBitIdenticalToTheClosedLoopSimulation) {
  const PidGains paper(1.5396, 0.5203, 0.01808, 1.6685, 10.0);
  const PidGains limited(2.0, 0.3, 0.02, 0.7, 8.0, -1.5, 2.5);
  struct Case {
    TransferFunction plant;
    double Ts;
    const PidGains* gains;
  };
  const std::vector<Case> cases = {
      {TransferFunction({1778}, {1, 81.15, 1813}, 0.0188), 0.001, &paper},  // fractional delay
      {TransferFunction({2.0}, {0.05, 1.0}, 0.003), 0.001, &limited},       // whole samples
      {TransferFunction({2.0}, {0.05, 1.0}), 0.001, &limited},              // no deadtime
      {TransferFunction({60.0}, {1, 12, 47, 60}, 0.0071), 0.002, &paper},   // third order
      {TransferFunction({1, 2, 3, 4, 5}, {1, 4, 8, 9, 5}, 0.0105), 0.002, &paper},  // order 4
      {TransferFunction({0.5, 1.0}, {1.0, 2.0}, 0.0025), 0.001, &limited},  // biproper, delayed
      {TransferFunction({0.5, 1.0}, {1.0, 2.0}), 0.001, &limited},  // biproper: u[k] reaches y[k]
      {TransferFunction({0.5, 1.0}, {1.0, 2.0}), 0.001, &paper},
  };
  for (const Case& c : cases) {
    ClosedLoopOptions options;
    options.Ts = c.Ts;
    options.horizon_s = 1.5;
    const double expected = SimulateClosedLoop(c.plant, *c.gains, options).ise;
    const TrackingCost cost(c.plant, c.Ts, 1.5);
    EXPECT_EQ(cost.Ise(Discretize(*c.gains, c.Ts)), expected) << c.plant.order();
    EXPECT_GT(expected, 0.0);
    // The measurement filters and the load step (the load objectives' loop), ISE and IAE.
    for (const int order : {0, 1, 2}) {
      const PidGains gains = c.gains->WithFilter({order, 0.004});
      for (const bool load : {false, true}) {
        const ClosedLoopOptions loop = load ? LoadLoop(options) : options;
        const ClosedLoopResponse response = SimulateClosedLoop(c.plant, gains, loop);
        const TrackingCost::Costs costs =
            TrackingCost(c.plant, loop).Evaluate(Discretize(gains, c.Ts));
        EXPECT_EQ(costs.ise, response.ise) << c.plant.order() << " filter " << order << load;
        EXPECT_EQ(costs.iae, response.iae) << c.plant.order() << " filter " << order << load;
        EXPECT_GT(response.iae, 0.0);
      }
    }
  }
}

TEST(TrackingCost, FollowsAReferenceProfile) {
  const TransferFunction plant({1778}, {1, 81.15, 1813}, 0.0188);
  const PidGains paper(1.5396, 0.5203, 0.01808, 1.6685, 10.0);
  ClosedLoopOptions options;
  options.horizon_s = 1.0;
  options.reference.resize(options.samples());
  for (std::size_t k = 0; k < options.reference.size(); ++k)
    options.reference[k] = std::sin(0.01 * static_cast<double>(k));
  const double expected = SimulateClosedLoop(plant, paper, options).ise;
  const TrackingCost cost(plant, 0.001, 1.0, options.reference);
  EXPECT_EQ(cost.Ise(Discretize(paper, 0.001)), expected);
}

TEST(TrackingCost, FeedthroughLoopWithoutAUniqueSolutionCostsInfinity) {
  // y = -2 u and Kp = 0.5: 1 + Kp D = 0 (SimulateClosedLoop refuses this loop).
  const TrackingCost cost(TransferFunction({-2.0}, {1.0}), 0.01, 1.0);
  EXPECT_EQ(cost.Ise(Discretize(PidGains(0.5, 0.1, 0.0, 1.0, 10.0), 0.01)), HUGE_VAL);
  EXPECT_LT(cost.Ise(Discretize(PidGains(0.25, 0.1, 0.0, 1.0, 10.0), 0.01)), HUGE_VAL);
}

TEST(TrackingCost, DivergingLoopCostsInfinity) {
  const TransferFunction plant({1.0}, {1.0, -1.0}, 0.5);  // unstable, long delay
  const TrackingCost cost(plant, 0.01, 200.0);
  EXPECT_EQ(cost.Ise(Discretize(PidGains(50.0, 0.1, 0.0, 1.0, 10.0), 0.01)), HUGE_VAL);
}

TEST(TrackingCost, RejectsInvalidOptions) {
  const TransferFunction plant({1.0}, {1.0, 1.0});
  EXPECT_THAT(
      [&] { TrackingCost(plant, -1.0, 1.0); },
      ::testing::ThrowsMessage<InvalidInput>(::testing::HasSubstr("Ts -1 s is not positive")));
  EXPECT_THAT(
      [&] {
        TrackingCost(plant, 0.1, 1.0, {1.0, 2.0});
      },
      ::testing::ThrowsMessage<InvalidInput>(::testing::HasSubstr("reference has 2 samples")));
}

// The same bit for bit with a dead zone and offset in front of the plant, with and
// without the compensator, with limits that bind after it, on plants of order 1 to 3 and
// with whole-sample and fractional deadtime.
TEST(TrackingCost, IsBitIdenticalToTheClosedLoopSimulationBehindADeadZone) {
  const analysis::InputMap map{0.3, analysis::DeadZone{-2.0, 1.8}};
  const PidGains paper(1.5396, 0.5203, 0.01808, 1.6685, 10.0);
  const PidGains limited(2.0, 0.3, 0.02, 0.7, 8.0, -1.5, 2.5);
  const std::vector<TransferFunction> plants = {
      TransferFunction({1778}, {1, 81.15, 1813}, 0.0188),
      TransferFunction({2.0}, {0.5, 1.0}, 0.05),
      TransferFunction({60.0}, {1, 12, 47, 60}, 0.0071),
      TransferFunction({1, 2, 3, 4, 5}, {1, 4, 8, 9, 5}, 0.0105),
  };
  int settling = 0;
  for (const TransferFunction& plant : plants) {
    for (const bool compensated : {true, false}) {
      for (const PidGains* gains : {&paper, &limited}) {
        ClosedLoopOptions options;
        options.horizon_s = 1.5;
        options.plant_input = map;
        if (compensated) options.compensator = CompensatorFor(map);
        const double expected = SimulateClosedLoop(plant, *gains, options).ise;
        const TrackingCost cost(plant, options);
        EXPECT_EQ(cost.Ise(Discretize(*gains, options.Ts)), expected)
            << plant.order() << " " << compensated;
        ClosedLoopOptions linear;
        linear.horizon_s = 1.5;
        const double linear_ise = SimulateClosedLoop(plant, *gains, linear).ise;
        if (linear_ise < 1e3) {  // a loop that diverges does so with or without the map
          ++settling;
          EXPECT_NE(expected, linear_ise);  // the map does act
        }
      }
    }
  }
  EXPECT_GE(settling, 8);
}

TEST(TrackingCost, RefusesABiproperPlantWithoutDeadtimeBehindADeadZone) {
  ClosedLoopOptions options;
  options.plant_input = analysis::InputMap{0.0, analysis::DeadZone{-0.1, 0.1}};
  EXPECT_THAT([&] { TrackingCost(TransferFunction({0.5, 1.0}, {1.0, 2.0}), options); },
              ::testing::ThrowsMessage<InvalidInput>(
                  ::testing::HasSubstr("ClosedLoopOptions::plant_input is set")));
  options.plant_input = {};
  options.noise_sd = 0.1;
  EXPECT_THAT(
      [&] {
        TrackingCost(TransferFunction({1.0}, {1.0, 2.0}), options);
      },
      ::testing::ThrowsMessage<InvalidInput>(::testing::HasSubstr("measurement noise")));
}

}  // namespace
}  // namespace identune::design

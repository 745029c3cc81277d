// The analysis step (workflow/analyze.h): Mks of the loop against a dense grid evaluated
// here from the formulas, not through the library's transfer functions; the load response
// against the tuner's load objectives and the integral identity IE = -Ti/Kp; analysis.json's
// keys for both.
#include "identune/workflow/analyze.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <nlohmann/json.hpp>

#include "identune/design/tuning_objective.h"
#include "identune/workflow/analysis_file.h"

namespace {

using identune::analysis::TransferFunction;
using identune::design::MeasurementFilter;
using identune::design::PidGains;
using identune::workflow::AnalyzeOptions;
using identune::workflow::AnalyzeStep;
using Complex = std::complex<double>;

// The paper's plant and Table 3 controller.
const TransferFunction kPaperPlant({1778.0}, {1.0, 81.15, 1813.0}, 0.0188);
const PidGains kPaperGains(1.5396, 0.5203, 0.01808, 1.6685, 10.0);

Complex PaperPlantAt(double w) {
  const Complex s(0.0, w);
  return 1778.0 / (s * s + 81.15 * s + 1813.0) * std::exp(-0.0188 * s);
}

// C(jw) of refined_pid.h's continuous forms, written out here.
Complex PidAt(const PidGains& g, double w) {
  const Complex s(0.0, w);
  if (g.filter().order == 0)
    return g.Kp() * (1.0 + 1.0 / (g.Ti() * s) + g.Td() * s / (1.0 + g.Td() * s / g.N()));
  const double Tf = g.filter().Tf;
  const Complex F = g.filter().order == 1 ? 1.0 / (Tf * s + 1.0)
                                          : 1.0 / (Tf * Tf * s * s + std::sqrt(2.0) * Tf * s + 1.0);
  return g.Kp() * (1.0 + 1.0 / (g.Ti() * s) + g.Td() * s) * F;
}

struct GridPeak {
  double value = 0.0, w = 0.0;
};

// max of f over `per_decade` logarithmic points per decade on [lo, hi], then the same again
// with a grid 1000 times as dense across the neighbours of the best point.
GridPeak DenseMaximum(const std::function<double(double)>& f, double lo, double hi, int per_decade,
                      bool refine) {
  const auto scan = [&f](double a, double b, int n) {
    GridPeak best;
    for (int i = 0; i <= n; ++i) {
      const double w = a * std::pow(b / a, static_cast<double>(i) / n);
      const double v = f(w);
      if (v > best.value) best = {v, w};
    }
    return best;
  };
  const int n = static_cast<int>(std::ceil(per_decade * std::log10(hi / lo)));
  GridPeak best = scan(lo, hi, n);
  if (refine) {
    const double step = std::pow(hi / lo, 1.0 / n);
    const GridPeak fine = scan(std::max(lo, best.w / step), std::min(hi, best.w * step), 2000);
    if (fine.value > best.value) best = fine;
  }
  return best;
}

// |C S| = |C/(1 + C G)| of the paper's plant with `gains`.
double NoiseToControl(const PidGains& gains, double w) {
  const Complex C = PidAt(gains, w);
  return std::abs(C / (1.0 + C * PaperPlantAt(w)));
}

AnalyzeOptions Horizon(double horizon_s) {
  AnalyzeOptions o;
  o.horizon_s = horizon_s;
  return o;
}

TEST(AnalyzeMks, EqualsADenseGridMaximumOfTheNoiseToControlGain) {
  // Without a measurement filter |C S| rises to its supremum Kp (1 + N) as w -> inf (the
  // loop is strictly proper, S -> 1): a grid to 1e8 rad/s comes within 1e-10 of it.
  const AnalyzeStep a = identune::workflow::Analyze(kPaperPlant, kPaperGains, AnalyzeOptions{});
  ASSERT_TRUE(a.loop.peaks.Mks.has_value());
  const double mks = *a.loop.peaks.Mks;
  const auto f = [](double w) { return NoiseToControl(kPaperGains, w); };
  const GridPeak grid = DenseMaximum(f, 1e-4, 1e8, 2000, /*refine=*/false);
  // The grid is a lower bound; the search is at least as high (to rounding) and no higher
  // than the grid refined about its best point, within 1e-6.
  EXPECT_GE(mks, grid.value * (1.0 - 1e-12));
  EXPECT_LE(mks, DenseMaximum(f, 1e-4, 1e8, 2000, true).value * (1.0 + 1e-6));
  EXPECT_NEAR(mks, 1.5396 * 11.0, 1e-9 * mks);
  EXPECT_TRUE(std::isinf(a.loop.peaks.Mks_frequency_rad_per_s.value_or(0.0)));
}

TEST(AnalyzeMks, IsOfTheFilteredControllerWhenTheGainsHaveAMeasurementFilter) {
  // The filter changes the high-frequency gain: of order 1, C F -> Kp Td/Tf as w -> inf
  // (the supremum here); of order 2, C F rolls off and |C S| peaks at a finite frequency.
  // Either way far below the unfiltered Kp (1 + N).
  for (const int order : {1, 2}) {
    const PidGains filtered = kPaperGains.WithFilter(MeasurementFilter{order, 0.004});
    const AnalyzeStep a = identune::workflow::Analyze(kPaperPlant, filtered, AnalyzeOptions{});
    ASSERT_TRUE(a.loop.peaks.Mks.has_value());
    const double mks = *a.loop.peaks.Mks;
    const auto f = [&filtered](double w) { return NoiseToControl(filtered, w); };
    const GridPeak grid = DenseMaximum(f, 1e-4, 1e8, 2000, false);
    const GridPeak refined = DenseMaximum(f, 1e-4, 1e8, 2000, true);
    EXPECT_GE(mks, grid.value * (1.0 - 1e-12)) << "order " << order;
    EXPECT_LE(mks, refined.value * (1.0 + 1e-6)) << "order " << order;
    EXPECT_LT(mks, 0.5 * 1.5396 * 11.0) << "order " << order;
    const double at = *a.loop.peaks.Mks_frequency_rad_per_s;
    if (order == 1) {
      EXPECT_NEAR(mks, 1.5396 * 0.01808 / 0.004, 1e-9 * mks);
      EXPECT_TRUE(std::isinf(at));
    } else {
      EXPECT_NEAR(at, refined.w, 1e-3 * refined.w);
    }
  }
}

TEST(AnalyzeMks, OfTheSampledLoopEqualsADenseGridOnTheUnitCircle) {
  // C(z) from the discrete algorithm's coefficients (refined_pid.h), the plant through the
  // library's exact ZOH, up to the Nyquist frequency pi/Ts where the sampled grid ends.
  AnalyzeOptions options;
  options.Ts = 0.002;
  options.sampled = true;
  const AnalyzeStep a = identune::workflow::Analyze(kPaperPlant, kPaperGains, options);
  ASSERT_TRUE(a.sampled && a.sampled->peaks.Mks);
  const identune::design::PidCoefficients c = identune::design::Discretize(kPaperGains, 0.002);
  const identune::analysis::SampledPlant plant(kPaperPlant, 0.002);
  const auto f = [&](double w) {
    const Complex z = std::polar(1.0, w * 0.002), q = 1.0 / z;
    const Complex C = c.Kp + c.bi * q / (1.0 - q) + c.bd * (1.0 - q) / (1.0 - c.ad * q);
    return std::abs(C / (1.0 + C * plant.Evaluate(z)));
  };
  const double nyquist = std::acos(-1.0) / 0.002;
  const double mks = *a.sampled->peaks.Mks;
  EXPECT_GE(mks, DenseMaximum(f, 1e-3, nyquist, 2000, false).value * (1.0 - 1e-12));
  EXPECT_LE(mks, DenseMaximum(f, 1e-3, nyquist, 2000, true).value * (1.0 + 1e-6));
}

TEST(AnalyzeLoadResponse, HasTheTunersLoadObjectivesBitForBit) {
  for (const PidGains& gains : {kPaperGains, kPaperGains.WithFilter(MeasurementFilter{2, 0.004})}) {
    const AnalyzeStep a = identune::workflow::Analyze(kPaperPlant, gains, AnalyzeOptions{});
    ASSERT_TRUE(a.load.has_value());
    identune::design::ClosedLoopOptions loop;  // analyze's defaults: Ts 1 ms, 2 s
    const identune::design::ObjectiveValues v =
        identune::design::EvaluateObjectives(kPaperPlant, gains, loop);
    EXPECT_EQ(a.load->response.ise, v.load_ise);
    EXPECT_EQ(a.load->response.iae, v.load_iae);
    // The set-point response is the tuner's set-point objective's loop.
    EXPECT_EQ(a.closed->ise, v.setpoint_ise);
    EXPECT_EQ(a.load->response.time.size(), 2000u);
    EXPECT_THAT(a.load->response.r, ::testing::Each(0.0));
  }
}

TEST(AnalyzeLoadResponse, SettlesAndIntegratesToMinusTiOverKp) {
  // With integral action the load is rejected: y -> 0 and u -> -1. The discrete integral
  // I = (Kp Ts/Ti) sum e must then reach -1, so IE = Ts sum e -> -Ti/Kp. What 10 s leave
  // of it is the tail of the loop's slow mode (near the PID's zero at -1/Ti): y(10 s) is
  // 2.4e-6 and the integral beyond about 2e-6, 6e-6 of Ti/Kp; hence 1e-5 of it here, and
  // 1e-8 once that tail, y(t_n) tau with tau from the decay over the last 4 s, is added.
  const AnalyzeStep a = identune::workflow::Analyze(kPaperPlant, kPaperGains, Horizon(10.0));
  ASSERT_TRUE(a.load.has_value());
  const auto& r = a.load->response;
  const double ie = -0.5203 / 1.5396;
  EXPECT_NEAR(r.y.back(), 0.0, 1e-5);
  EXPECT_NEAR(r.u.back(), -1.0, 1e-5);
  EXPECT_NEAR(a.load->ie, ie, 1e-5 * std::abs(ie));
  const double tau = (r.time.back() - r.time[6000]) / std::log(r.y[6000] / r.y.back());
  EXPECT_NEAR(a.load->ie - r.y.back() * tau, ie, 1e-8 * std::abs(ie));
  // The peak: the largest |y| and where it is, within the first second (the load shows
  // after the 18.8 ms deadtime).
  const auto peak = std::max_element(r.y.begin(), r.y.end(),
                                     [](double p, double q) { return std::abs(p) < std::abs(q); });
  EXPECT_EQ(a.load->peak_abs_y, std::abs(*peak));
  EXPECT_EQ(a.load->peak_time_s, r.time[static_cast<std::size_t>(peak - r.y.begin())]);
  EXPECT_GT(a.load->peak_time_s, 0.0188);
  EXPECT_LT(a.load->peak_time_s, 1.0);
}

TEST(AnalyzeLoadResponse, IsWrittenToAnalysisJsonBesideTheStepResponse) {
  const AnalyzeStep a = identune::workflow::Analyze(kPaperPlant, kPaperGains, AnalyzeOptions{});
  const nlohmann::json j = nlohmann::json::parse(identune::workflow::FormatAnalysisFile(a));
  const nlohmann::json& load = j.at("load_response");
  EXPECT_EQ(load.at("ise").get<double>(), a.load->response.ise);
  EXPECT_EQ(load.at("iae").get<double>(), a.load->response.iae);
  EXPECT_EQ(load.at("ie").get<double>(), a.load->ie);
  EXPECT_EQ(load.at("peak_abs_y").get<double>(), a.load->peak_abs_y);
  EXPECT_EQ(load.at("peak_time_s").get<double>(), a.load->peak_time_s);
  EXPECT_EQ(load.at("series").at("y").get<std::vector<double>>(), a.load->response.y);
  EXPECT_EQ(load.at("series").at("u").size(), 2000u);
  EXPECT_EQ(j.at("loop").at("Mks").get<double>(), *a.loop.peaks.Mks);
  EXPECT_FALSE(j.at("loop").contains("noise_to_control_peak"));
  // Without a controller: no load response and no Mks.
  const AnalyzeStep plant =
      identune::workflow::Analyze(kPaperPlant, std::nullopt, AnalyzeOptions{});
  const nlohmann::json p = nlohmann::json::parse(identune::workflow::FormatAnalysisFile(plant));
  EXPECT_FALSE(p.contains("load_response"));
  EXPECT_TRUE(p.at("loop").at("Mks").is_null());
}

}  // namespace

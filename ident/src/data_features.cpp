#include "identune/ident/data_features.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace identune::ident {
namespace {

// Narrowest dead zone reported, as a share of the span of the settled input levels.
constexpr double kMinZoneShare = 0.05;

// What one hold shows (data_features.h).
struct HoldShape {
  double u = 0.0;
  double m1 = 0.0, m2 = 0.0, m3 = 0.0;  // segment means
  double mean_se = 0.0;    // standard error of m3: segment 3's standard deviation / sqrt(n)
  double spacing_s = 0.0;  // time between segment centres
  bool ramps = false;
  bool settled = false;
};

double Mean(const std::vector<double>& y, std::size_t from, std::size_t to) {
  double sum = 0.0;
  for (std::size_t k = from; k < to; ++k) sum += y[k];
  return sum / static_cast<double>(to - from);
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

// Runs of exactly constant input of at least kMinHoldSamples samples: [begin, end).
std::vector<std::pair<std::size_t, std::size_t>> Holds(const std::vector<double>& u) {
  std::vector<std::pair<std::size_t, std::size_t>> holds;
  for (std::size_t begin = 0; begin < u.size();) {
    std::size_t end = begin + 1;
    while (end < u.size() && u[end] == u[begin]) ++end;
    if (end - begin >= kMinHoldSamples) holds.emplace_back(begin, end);
    begin = end;
  }
  return holds;
}

// Robust noise sigma: MAD of the second differences inside the holds / sqrt(6) (white
// noise of variance s^2 gives second differences of variance 6 s^2; a smooth response adds
// little). Falls back to their RMS when more than half are zero (quantised, noise-free).
double NoiseSd(const std::vector<double>& y,
               const std::vector<std::pair<std::size_t, std::size_t>>& holds) {
  std::vector<double> second;
  for (const auto& [begin, end] : holds) {
    for (std::size_t k = begin + 2; k < end; ++k) second.push_back(y[k] - 2 * y[k - 1] + y[k - 2]);
  }
  if (second.empty()) return 0.0;
  std::vector<double> magnitude(second.size());
  std::transform(second.begin(), second.end(), magnitude.begin(),
                 [](double v) { return std::abs(v); });
  const double mad = Median(magnitude);
  if (mad > 0.0) return 1.4826 * mad / std::sqrt(6.0);
  double squares = 0.0;
  for (const double v : second) squares += v * v;
  return std::sqrt(squares / static_cast<double>(second.size()) / 6.0);
}

HoldShape Shape(const IoData& data, std::size_t begin, std::size_t end, double sigma) {
  const std::vector<double>& y = data.y();
  const std::size_t segment = (end - begin) / 4;
  const std::size_t s1 = end - 3 * segment, s2 = end - 2 * segment, s3 = end - segment;
  HoldShape h;
  h.u = data.u()[begin];
  h.m1 = Mean(y, s1, s2);
  h.m2 = Mean(y, s2, s3);
  h.m3 = Mean(y, s3, end);
  double squares = 0.0;
  for (std::size_t k = s3; k < end; ++k) squares += (y[k] - h.m3) * (y[k] - h.m3);
  h.mean_se = std::sqrt(squares) / static_cast<double>(segment);
  h.spacing_s = static_cast<double>(segment) * data.Ts();
  const double limit = kSignificance * sigma * std::sqrt(2.0 / static_cast<double>(segment));
  const double d12 = h.m2 - h.m1, d23 = h.m3 - h.m2;
  // What the hold moved the output by: a change of the last segments that is a small share
  // of it is a settled response, however significant against the noise (the ripple of a
  // moving drive is coloured and grows with speed: a white-noise bar calls every moving
  // hold unsettled); a ramp moves on by a large share of it.
  const double moved = kSettledShare * std::abs(h.m3 - y[begin]);
  h.settled = std::abs(d23) <= std::max(limit, moved);
  h.ramps = std::abs(d12) > limit && std::abs(d23) > std::max(limit, moved) && d12 * d23 > 0 &&
            d23 / d12 <= kLinearRamp && d23 / d12 >= 1.0 / kLinearRamp;
  return h;
}

std::size_t DistinctLevels(std::vector<double> levels) {
  std::sort(levels.begin(), levels.end());
  return static_cast<std::size_t>(std::unique(levels.begin(), levels.end()) - levels.begin());
}

// The ramp rates follow the input rather than the output (data_features.h).
bool RatesFollowTheInput(const std::vector<HoldShape>& shapes) {
  std::vector<const HoldShape*> used;
  for (const HoldShape& h : shapes) {
    if (h.ramps || h.settled) used.push_back(&h);
  }
  if (used.size() < 4) return true;  // too few holds to tell: the ramps decide
  Eigen::MatrixXd a(used.size(), 3);
  Eigen::VectorXd r(used.size());
  double m_lo = used[0]->m2, m_hi = m_lo;
  for (std::size_t i = 0; i < used.size(); ++i) {
    const HoldShape& h = *used[i];
    a(static_cast<Eigen::Index>(i), 0) = h.u;
    a(static_cast<Eigen::Index>(i), 1) = h.m2;
    a(static_cast<Eigen::Index>(i), 2) = 1.0;
    r(static_cast<Eigen::Index>(i)) = (h.m3 - h.m1) / (2.0 * h.spacing_s);
    m_lo = std::min(m_lo, h.m2);
    m_hi = std::max(m_hi, h.m2);
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < 3) return true;
  const Eigen::Vector3d coefficients = qr.solve(r);
  const double r_range = r.maxCoeff() - r.minCoeff();
  return std::abs(coefficients(1)) * (m_hi - m_lo) < 0.2 * r_range;
}

struct Level {
  double u = 0.0, y = 0.0, mean_se = 0.0;
};

// Slope of the least-squares line through levels [from, to) (at least two).
double Slope(const std::vector<Level>& levels, std::size_t from, std::size_t to) {
  const auto n = static_cast<double>(to - from);
  double mu = 0.0, my = 0.0;
  for (std::size_t i = from; i < to; ++i) {
    mu += levels[i].u / n;
    my += levels[i].y / n;
  }
  double suu = 0.0, suy = 0.0;
  for (std::size_t i = from; i < to; ++i) {
    suu += (levels[i].u - mu) * (levels[i].u - mu);
    suy += (levels[i].u - mu) * (levels[i].y - my);
  }
  return suu > 0.0 ? suy / suu : 0.0;
}

// Where the line through levels [from, to) reaches the output y0; none for one level.
std::optional<double> Crossing(const std::vector<Level>& levels, std::size_t from, std::size_t to,
                               double y0) {
  if (to - from < 2) return std::nullopt;
  const double slope = Slope(levels, from, to);
  if (slope == 0.0) return std::nullopt;
  double mu = 0.0, my = 0.0;
  for (std::size_t i = from; i < to; ++i) {
    mu += levels[i].u / static_cast<double>(to - from);
    my += levels[i].y / static_cast<double>(to - from);
  }
  return mu + (y0 - my) / slope;
}

// The output's quantum: the smallest non-zero step between neighbouring samples in the
// holds, when at least a fifth of those steps are exactly zero (an encoder, an ADC); else 0.
// Level means of quantised data are uncertain by a quantum however long the hold.
double Quantum(const std::vector<double>& y,
               const std::vector<std::pair<std::size_t, std::size_t>>& holds) {
  std::size_t steps = 0, zeros = 0;
  double quantum = std::numeric_limits<double>::infinity();
  for (const auto& [begin, end] : holds) {
    for (std::size_t k = begin + 1; k < end; ++k) {
      const double step = std::abs(y[k] - y[k - 1]);
      ++steps;
      if (step == 0.0) {
        ++zeros;
      } else {
        quantum = std::min(quantum, step);
      }
    }
  }
  return 5 * zeros >= steps && std::isfinite(quantum) ? quantum : 0.0;
}

DeadZoneEvidence FindDeadZone(const std::vector<HoldShape>& shapes, double output_range,
                              double quantum) {
  // Settled holds averaged per input level, sorted by input.
  std::vector<HoldShape> settled;
  for (const HoldShape& h : shapes) {
    if (h.settled) settled.push_back(h);
  }
  std::sort(settled.begin(), settled.end(),
            [](const HoldShape& a, const HoldShape& b) { return a.u < b.u; });
  std::vector<Level> levels;
  for (std::size_t i = 0; i < settled.size();) {
    std::size_t j = i;
    Level level{settled[i].u, 0.0, 0.0};
    while (j < settled.size() && settled[j].u == settled[i].u) {
      level.y += settled[j].m3;
      level.mean_se = std::max(level.mean_se, settled[j].mean_se);
      ++j;
    }
    level.y /= static_cast<double>(j - i);
    levels.push_back(level);
    i = j;
  }
  DeadZoneEvidence best;
  if (levels.size() < 3) return best;
  double best_width = 0.0;
  const double input_span = levels.back().u - levels.front().u;
  const double floor = 1e-9 * output_range;  // rounding, for noise-free records
  for (std::size_t a = 0; a < levels.size(); ++a) {
    // The longest run from a whose outputs agree within the significance bar of a
    // difference of two level means (data_features.h).
    const auto tolerance = [&](double se) {
      return std::max(kSignificance * std::sqrt(2.0) * se, quantum) + floor;
    };
    double lo = levels[a].y, hi = lo, se = levels[a].mean_se;
    std::size_t b = a + 1;
    for (; b < levels.size(); ++b) {
      const double nlo = std::min(lo, levels[b].y), nhi = std::max(hi, levels[b].y);
      const double nse = std::max(se, levels[b].mean_se);
      if (nhi - nlo > tolerance(nse)) break;
      lo = nlo;
      hi = nhi;
      se = nse;
    }
    if (b - a < 2) continue;
    const double width = levels[b - 1].u - levels[a].u;
    // The gain outside the run, from the side with more levels (at least two).
    const std::size_t below = a, above = levels.size() - b;
    double gain = 0.0;
    if (below >= 2) gain = std::max(gain, std::abs(Slope(levels, 0, a)));
    if (above >= 2) gain = std::max(gain, std::abs(Slope(levels, b, levels.size())));
    if (gain * width <= 5.0 * tolerance(se) || width < kMinZoneShare * input_span ||
        width <= best_width) {
      continue;
    }
    DeadZoneEvidence zone;
    zone.shown = true;
    zone.flat_input_min = levels[a].u;
    zone.flat_input_max = levels[b - 1].u;
    zone.flat_output = 0.0;
    for (std::size_t i = a; i < b; ++i) {
      zone.flat_output += levels[i].y / static_cast<double>(b - a);
    }
    zone.reaches_below = below > 0;
    zone.reaches_above = above > 0;
    // Each edge: where the line beyond reaches the flat output, kept between the last flat
    // level and the first moving one; with one level beyond, halfway between them.
    if (below > 0) {
      const double first_moving = levels[a - 1].u;
      const std::optional<double> x = Crossing(levels, 0, a, zone.flat_output);
      zone.lower =
          std::clamp(x.value_or(0.5 * (first_moving + levels[a].u)), first_moving, levels[a].u);
    }
    if (above > 0) {
      const double first_moving = levels[b].u;
      const std::optional<double> x = Crossing(levels, b, levels.size(), zone.flat_output);
      zone.upper = std::clamp(x.value_or(0.5 * (first_moving + levels[b - 1].u)), levels[b - 1].u,
                              first_moving);
    }
    best = zone;
    best_width = width;
  }
  return best;
}

}  // namespace

DataFeatures DetectFeatures(const IoData& data) {
  DataFeatures features;
  const auto holds = Holds(data.u());
  features.holds = holds.size();
  if (holds.empty()) return features;
  const double sigma = NoiseSd(data.y(), holds);
  features.noise_sd = sigma;
  const auto [y_lo, y_hi] = std::minmax_element(data.y().begin(), data.y().end());
  const double output_range = *y_hi - *y_lo;
  // A noise-free record has sigma 0: changes count as significant above rounding.
  const double sigma_floor = std::max(sigma, 1e-12 * output_range);
  std::vector<HoldShape> shapes;
  std::vector<double> ramp_levels;
  for (const auto& [begin, end] : holds) {
    shapes.push_back(Shape(data, begin, end, sigma_floor));
    if (shapes.back().ramps) ramp_levels.push_back(shapes.back().u);
    features.integrating.ramping_holds += shapes.back().ramps ? 1 : 0;
    features.integrating.settled_holds += shapes.back().settled ? 1 : 0;
    if (shapes.back().settled) features.settled.push_back({shapes.back().u, shapes.back().m3});
  }
  IntegratingEvidence& integrating = features.integrating;
  integrating.ramp_levels = DistinctLevels(ramp_levels);
  integrating.shown = integrating.ramping_holds >= 2 && integrating.ramp_levels >= 2 &&
                      3 * integrating.ramping_holds >= shapes.size() && RatesFollowTheInput(shapes);
  if (!integrating.shown) {
    features.dead_zone = FindDeadZone(shapes, output_range, Quantum(data.y(), holds));
  }
  return features;
}

}  // namespace identune::ident

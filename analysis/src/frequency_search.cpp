#include "identune/analysis/frequency_search.h"

#include <cmath>

namespace identune::analysis {

double BisectFrequency(const std::function<bool(double)>& above, double a, double b) {
  const bool at_a = above(a);
  for (int i = 0; i < 200 && b - a > 1e-15 * b; ++i) {
    const double m = std::sqrt(a * b);
    if (above(m) == at_a) {
      a = m;
    } else {
      b = m;
    }
  }
  return 0.5 * (a + b);
}

double MaximizeFrequency(const std::function<double(double)>& g, double a, double b,
                         double log_tolerance) {
  const double r = (std::sqrt(5.0) - 1.0) / 2.0;
  double x = std::log(a), y = std::log(b);
  double c = y - r * (y - x), d = x + r * (y - x);
  double gc = g(std::exp(c)), gd = g(std::exp(d));
  for (int i = 0; i < 200 && y - x > log_tolerance; ++i) {
    if (gc > gd) {
      y = d;
      d = c;
      gd = gc;
      c = y - r * (y - x);
      gc = g(std::exp(c));
    } else {
      x = c;
      c = d;
      gc = gd;
      d = x + r * (y - x);
      gd = g(std::exp(d));
    }
  }
  return std::exp(0.5 * (x + y));
}

}  // namespace identune::analysis

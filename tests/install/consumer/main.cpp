// A program outside the identune tree: uses the installed headers and libraries and checks
// one result against a hand calculation, so a broken install fails loudly.
#include <identune/analysis/simulation.h>
#include <identune/ident/fit_metrics.h>

#include <cmath>
#include <cstdio>

int main() {
  const identune::analysis::TransferFunction g({2.0}, {0.5, 1.0}, 0.0);
  const auto y = identune::analysis::StepResponse(g, 0.01, 51);  // 0.5 s
  const double expected = 2.0 * (1.0 - std::exp(-1.0));
  const double fit = identune::ident::FitPercent(y, y);
  if (std::abs(y.back() - expected) > 1e-12 || fit != 100.0) {
    std::fprintf(stderr, "consumer: wrong result %.17g (expected %.17g)\n", y.back(), expected);
    return 1;
  }
  std::printf("consumer: step response at 0.5 s = %.6f, as expected\n", y.back());
  return 0;
}

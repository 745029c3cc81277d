#include "progress_bar.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "identune/workflow/text_format.h"

namespace identune::cli {

ProgressBar::ProgressBar(std::string label, int total)
    : label_(std::move(label)),
      total_(std::max(1, total)),
      enabled_(total >= 0 && isatty(STDERR_FILENO) == 1) {}

ProgressBar::~ProgressBar() {
  if (drawn_) std::fputs("\n", stderr);
}

void ProgressBar::Update(int done, const std::string& status) {
  if (!enabled_) return;
  constexpr int kWidth = 24;
  const int filled = std::clamp(done * kWidth / total_, 0, kWidth);
  fmt::print(stderr, "\r{} [{}{}] {:>4}/{}  {}\x1b[K", label_, std::string(filled, '#'),
             std::string(kWidth - filled, '-'), done, total_, status);
  std::fflush(stderr);
  drawn_ = true;
}

design::TuningProgress TuningStatus(ProgressBar& bar) {
  return [&bar](int generation, double best) {
    bar.Update(generation, std::isfinite(best) ? "best ISE " + workflow::FormatNumber(best)
                                               : std::string("no feasible candidate yet"));
  };
}

}  // namespace identune::cli

#include "progress_bar.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "identune/workflow/choices.h"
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

design::TuningProgress TuningStatus(ProgressBar& bar, design::TuningObjective objective) {
  return [&bar, label = "best " + workflow::ObjectiveLabel(objective) + " "](int generation,
                                                                             double best) {
    bar.Update(generation, std::isfinite(best) ? label + workflow::FormatNumber(best)
                                               : std::string("no feasible candidate yet"));
  };
}

workflow::TradeoffProgress TradeoffStatus(ProgressBar& bar, ProgressBar& tuning) {
  return [&bar, &tuning](int done, int total) {
    tuning.HandOver();
    bar.Update(done, fmt::format("point {} of {} tuned", done, total));
  };
}

}  // namespace identune::cli

#include "render/summary_printer.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <utility>

#include "identune/workflow/text_format.h"

namespace identune::cli {
namespace {

void AppendSignal(fmt::memory_buffer& out, const char* role, const std::string& name,
                  const std::string& unit, const ident::SignalStatistics& s) {
  fmt::format_to(std::back_inserter(out), "  {:<7} {:<12} {:<8} {:>11} {:>11} {:>11} {:>11}\n",
                 role, name, unit.empty() ? "-" : unit, workflow::FormatNumber(s.min),
                 workflow::FormatNumber(s.max), workflow::FormatNumber(s.mean),
                 workflow::FormatNumber(s.std));
}

// How a .mat variable can be selected as a signal.
std::string SignalUse(const ident::MatVariable& v) {
  if (!v.not_a_signal.empty()) {
    if (v.not_a_signal == "scalar") return "no: scalar (a variable Ts is the sample time)";
    return "no: " + v.not_a_signal;
  }
  if (v.dims.size() == 2 && v.dims[0] > 1 && v.dims[1] > 1) {
    return fmt::format("columns {0}:1 .. {0}:{1}", v.name, v.dims[1]);
  }
  const bool converted = v.class_name != "double";
  return converted ? "yes (converted to double)" : "yes";
}

}  // namespace

std::string FormatMatVariables(const std::string& source,
                               const std::vector<ident::MatVariable>& variables) {
  std::size_t width = 8;
  for (const ident::MatVariable& v : variables) width = std::max(width, v.name.size());
  std::string out = fmt::format("{}: MAT file, {} variable{}\n", source, variables.size(),
                                variables.size() == 1 ? "" : "s");
  out +=
      fmt::format("  {:<{}} {:<13} {:<16} {}\n", "variable", width, "size", "class", "as a signal");
  for (const ident::MatVariable& v : variables) {
    const std::string class_name = v.complex ? v.class_name + " complex" : v.class_name;
    out += fmt::format("  {:<{}} {:<13} {:<16} {}\n", v.name, width, ident::FormatMatSize(v.dims),
                       class_name, SignalUse(v));
  }
  return out;
}

std::string FormatDataSummary(const std::string& source, const ident::IoData& data,
                              const ident::DataSummary& summary) {
  fmt::memory_buffer out;
  auto add = [&]<typename... Args>(fmt::format_string<Args...> format, Args&&... args) {
    fmt::format_to(std::back_inserter(out), format, std::forward<Args>(args)...);
  };
  add("{}: {} samples, Ts {} s ({} Hz), duration {} s\n", source, summary.samples,
      workflow::FormatNumber(summary.Ts), workflow::FormatNumber(1.0 / summary.Ts),
      workflow::FormatNumber(summary.duration_s));
  add("  {:<7} {:<12} {:<8} {:>11} {:>11} {:>11} {:>11}\n", "signal", "column", "unit", "min",
      "max", "mean", "std");
  AppendSignal(out, "input", data.input_name(), data.input_unit(), summary.input);
  AppendSignal(out, "output", data.output_name(), data.output_unit(), summary.output);
  if (summary.time_constant_estimate_s) {
    const double tau = *summary.time_constant_estimate_s;
    add("dominant time constant (the deadtime scan's first-order start): {} s, {} samples\n",
        workflow::FormatNumber(tau), workflow::FormatNumber(std::round(tau / summary.Ts)));
  } else {
    add("dominant time constant: no first-order estimate (the data do not look like a stable "
        "lag)\n");
  }
  if (summary.warnings.empty()) {
    add("no warnings\n");
  } else {
    for (const std::string& warning : summary.warnings) add("warning: {}\n", warning);
  }
  return fmt::to_string(out);
}

}  // namespace identune::cli

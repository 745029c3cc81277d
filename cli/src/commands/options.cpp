// Options and checks shared by the subcommands (declared in commands.h).
#include <cmath>
#include <string>

#include "commands.h"

namespace identune::cli {
namespace {

CLI::Validator NumberCheck(const char* rule, bool (*accept)(double)) {
  return CLI::Validator(
      [rule, accept](std::string& text) -> std::string {
        double value = 0.0;
        if (!CLI::detail::lexical_cast(text, value)) return "'" + text + "' is not a number";
        if (!std::isfinite(value) || !accept(value)) {
          return std::string("must be ") + rule + ", got " + text;
        }
        return {};
      },
      rule);
}

}  // namespace

const CLI::Validator kPositive = NumberCheck("> 0", [](double v) { return v > 0.0; });
const CLI::Validator kNonNegative = NumberCheck(">= 0", [](double v) { return v >= 0.0; });

CLI::Option* AddOutputOptions(CLI::App& command, std::string& out, bool& force,
                              const std::string& description) {
  command.add_flag("--force", force, "Replace --out if it exists (atomically)");
  return command.add_option("--out", out, description);
}

void AddColumnOptions(CLI::App& command, ident::CsvOptions& options, const char* Ts_option) {
  command.add_option("--time", options.time_column, "Name of the time column [s]")
      ->capture_default_str();
  command.add_option("--input", options.input_column, "Name of the input column")
      ->capture_default_str();
  command.add_option("--output", options.output_column, "Name of the output column")
      ->capture_default_str();
  command
      .add_option(Ts_option, options.Ts, "Sample time [s]; needed when the file has no time column")
      ->check(kPositive);
}

void AddFrfOption(CLI::App& command, int& segment_samples) {
  command
      .add_option("--frf-segment", segment_samples,
                  "Empirical frequency response (Welch, Hann, 50 % overlap): segment length L "
                  "[samples]. 0: the smallest power of two >= 8 response lengths of the "
                  "recommended model and >= N/32, at most N/8 (at least 15 averages)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
}

}  // namespace identune::cli

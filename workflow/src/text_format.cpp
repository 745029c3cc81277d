#include "identune/workflow/text_format.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace identune::workflow {
namespace {

std::string FormatPolynomial(const std::vector<double>& coefficients) {
  std::string text;
  const int degree = static_cast<int>(coefficients.size()) - 1;
  for (int i = 0; i <= degree; ++i) {
    const double c = coefficients[static_cast<std::size_t>(i)];
    const int power = degree - i;
    if (c == 0.0 && degree > 0) continue;
    const double magnitude = std::abs(c);
    if (text.empty()) {
      if (c < 0) text += "-";
    } else {
      text += c < 0 ? " - " : " + ";
    }
    if (magnitude != 1.0 || power == 0) text += FormatNumber(magnitude);
    if (power > 0 && magnitude != 1.0) text += " ";
    if (power == 1) text += "s";
    if (power > 1) text += fmt::format("s^{}", power);
  }
  return text;
}

}  // namespace

std::string FormatNumber(double value) { return fmt::format("{:.6g}", value); }

std::string FormatOrNone(const std::optional<double>& value, std::string_view unit) {
  return value ? FormatNumber(*value) + std::string(unit) : std::string("none");
}

std::string FormatFinite(double value, std::string_view otherwise) {
  return std::isfinite(value) ? FormatNumber(value) : std::string(otherwise);
}

std::string FormatFinite(const std::optional<double>& value, std::string_view otherwise) {
  return value ? FormatFinite(*value, otherwise) : std::string(otherwise);
}

std::string FormatTransferFunction(const analysis::TransferFunction& g) {
  std::string numerator = FormatPolynomial(g.num());
  if (g.num().size() > 1) numerator = "(" + numerator + ")";
  std::string text = numerator;
  if (g.delay_s() > 0.0) text += fmt::format(" e^(-{} s)", FormatNumber(g.delay_s()));
  if (g.order() > 0) text += fmt::format(" / ({})", FormatPolynomial(g.den()));
  return text;
}

std::string Wrap(std::string_view text, std::size_t width) {
  std::string out;
  while (!text.empty()) {
    const std::size_t end = std::min(text.find('\n'), text.size());
    std::string_view line = text.substr(0, end);
    const bool newline = end < text.size();
    text.remove_prefix(std::min(end + 1, text.size()));
    while (line.size() > width) {
      std::size_t cut = line.rfind(' ', width);
      if (cut == std::string_view::npos || cut == 0) cut = line.find(' ', width);
      if (cut == std::string_view::npos) break;
      out.append(line.substr(0, cut)).push_back('\n');
      line.remove_prefix(cut + 1);
    }
    out.append(line);
    if (newline) out.push_back('\n');
  }
  return out;
}

}  // namespace identune::workflow

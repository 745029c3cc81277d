#include "identune/workflow/export_file.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "identune/workflow/choices.h"
#include "identune/workflow/json_util.h"

namespace identune::workflow {

std::string FormatExportHeader(const ExportStep& step) {
  design::HeaderOptions header;
  header.type = step.real_type;
  header.prefix = step.prefix;
  header.provenance = step.provenance_lines;
  header.compensator = step.compensator;
  return design::FormatCHeader(step.coefficients, header);
}

std::string FormatExportJson(const ExportStep& step) {
  using nlohmann::json;
  const design::PidCoefficients& c = step.coefficients;
  const design::PidGains& g = step.gains;
  // Values as the firmware's type holds them: rounded to float for --type float.
  auto value = [&](double v) {
    if (!std::isfinite(v)) return json(nullptr);
    return step.real_type == design::RealType::kFloat
               ? json(static_cast<double>(static_cast<float>(v)))
               : json(v);
  };
  json root = {{"identune", IDENTUNE_VERSION},
               {"type", RealTypeName(step.real_type)},
               {"prefix", step.prefix},
               {"Ts", step.Ts},
               {"coefficients",
                {{"Kp", value(c.Kp)},
                 {"b", value(c.b)},
                 {"bi", value(c.bi)},
                 {"ad", value(c.ad)},
                 {"bd", value(c.bd)},
                 {"ao", value(c.ao)},
                 {"umin", value(c.umin)},
                 {"umax", value(c.umax)}}},
               {"gains",
                {{"Kp", g.Kp()},
                 {"Ti", FiniteOrNull(g.Ti())},
                 {"Td", g.Td()},
                 {"b", g.b()},
                 {"N", g.N()},
                 {"Tt", FiniteOrNull(g.Tt())},
                 {"umin", FiniteOrNull(g.umin())},
                 {"umax", FiniteOrNull(g.umax())}}},
               {"provenance", step.provenance}};
  if (const auto& k = step.compensator) {
    root["coefficients"]["u0"] = value(k->u0);
    root["coefficients"]["lower"] = value(k->lower);
    root["coefficients"]["upper"] = value(k->upper);
    root["coefficients"]["w"] = value(k->w);
  }
  if (c.filter_order != 0) {
    // The measurement filter (refined_pid.h): yf = f0 y + f1 yf_prev + f2 yf_prev2.
    root["coefficients"]["filter_order"] = c.filter_order;
    root["coefficients"]["f0"] = value(c.f0);
    root["coefficients"]["f1"] = value(c.f1);
    root["coefficients"]["f2"] = value(c.f2);
    root["gains"]["filter_order"] = g.filter().order;
    root["gains"]["Tf"] = g.filter().Tf;
  }
  root["provenance"]["lines"] = step.provenance_lines;
  return FormatJson(root, 1) + "\n";
}

}  // namespace identune::workflow

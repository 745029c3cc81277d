// The string choices of the settings and the files, one table per enum: the CLI maps the
// text to the enum when it parses (Choice in cli/src/commands/commands.h), Python when a
// keyword is set (python/src/settings.cpp), and the writers name the enum with the same
// text (gains.json "ms_loop", the export's "type"). The first entry of each table is the
// library's default.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "identune/design/firmware_header.h"
#include "identune/design/loop_screen.h"
#include "identune/design/pid_tuner.h"
#include "identune/design/tuning_objective.h"
#include "identune/ident/process_fit.h"

namespace identune::workflow {

template <typename E>
using ChoiceTable = std::vector<std::pair<std::string, E>>;

/// --ms-loop, gains.json "ms_loop".
inline const ChoiceTable<design::LoopScreen::Loop> kLoops = {
    {"continuous", design::LoopScreen::Loop::kContinuous},
    {"sampled", design::LoopScreen::Loop::kSampled}};
/// --robust-objective, gains.json "objective": {"robust"}.
inline const ChoiceTable<design::RobustObjective> kRobustObjectives = {
    {"max", design::RobustObjective::kWorstCase}, {"mean", design::RobustObjective::kMean}};
/// --objective, gains.json "objective": {"name"}.
inline const ChoiceTable<design::TuningObjective> kObjectives = {
    {"setpoint-ise", design::TuningObjective::kSetpointIse},
    {"setpoint-iae", design::TuningObjective::kSetpointIae},
    {"load-iae", design::TuningObjective::kLoadIae},
    {"load-ise", design::TuningObjective::kLoadIse},
    {"load-ie", design::TuningObjective::kLoadIe}};
/// --filter: the measurement filter's order (TuningOptions::filter_order), none 0; gains.json
/// "filter_order" is the number.
inline const ChoiceTable<int> kFilterOrders = {{"none", 0}, {"1", 1}, {"2", 2}};
/// --N's word for a tuned N (TuningOptions::tune_N) in place of a number; gains.json
/// "N_tuned".
inline constexpr const char* kTuneN = "tune";
/// --tradeoff: the trade-off front swept after the tuning (design/tradeoff.h), or none;
/// gains.json "tradeoff": {"limit"}.
enum class TradeoffChoice { kNone, kMs, kMks };
inline const ChoiceTable<TradeoffChoice> kTradeoffs = {
    {"none", TradeoffChoice::kNone}, {"ms", TradeoffChoice::kMs}, {"mks", TradeoffChoice::kMks}};
/// export --type, the export JSON's "type".
inline const ChoiceTable<design::RealType> kRealTypes = {{"float", design::RealType::kFloat},
                                                         {"double", design::RealType::kDouble}};
/// export --format: what `export` writes.
enum class ExportFormat { kC, kJson };
inline const ChoiceTable<ExportFormat> kExportFormats = {{"c", ExportFormat::kC},
                                                         {"json", ExportFormat::kJson}};
/// fit --initial, models.json "initial".
inline const ChoiceTable<ident::InitialCondition> kInitialConditions = {
    {"estimate", ident::InitialCondition::kEstimate},
    {"steady", ident::InitialCondition::kSteady},
    {"rest", ident::InitialCondition::kRest}};

/// fit --deadzone: auto adds a dead zone to the candidates when the data show one.
enum class DeadZoneChoice { kAuto, kNone, kSymmetric, kAsymmetric };
inline const ChoiceTable<DeadZoneChoice> kDeadZoneChoices = {
    {"auto", DeadZoneChoice::kAuto},
    {"none", DeadZoneChoice::kNone},
    {"symmetric", DeadZoneChoice::kSymmetric},
    {"asymmetric", DeadZoneChoice::kAsymmetric}};

/// The table's names as a message lists them: "continuous, sampled".
template <typename E>
std::string ChoiceNames(const ChoiceTable<E>& table) {
  std::string names;
  for (const auto& [name, value] : table) names += (names.empty() ? "" : ", ") + name;
  return names;
}

/// "" when `text` is one of the table's names, else "'discrete' is not one of continuous,
/// sampled".
template <typename E>
std::string ChoiceViolation(const ChoiceTable<E>& table, const std::string& text) {
  for (const auto& [name, value] : table) {
    if (name == text) return {};
  }
  return "'" + text + "' is not one of " + ChoiceNames(table);
}

/// The text of `value` in `table` (every enum value has one: the tables are complete).
template <typename E>
const std::string& NameOf(const ChoiceTable<E>& table, E value) {
  for (const auto& [name, v] : table) {
    if (v == value) return name;
  }
  return table.front().first;
}

inline const std::string& LoopName(design::LoopScreen::Loop v) { return NameOf(kLoops, v); }
inline const std::string& RobustObjectiveName(design::RobustObjective v) {
  return NameOf(kRobustObjectives, v);
}
inline const std::string& ObjectiveName(design::TuningObjective v) {
  return NameOf(kObjectives, v);
}
/// How the terminal and the export's provenance name the objective: "ISE" for the paper's
/// (as they always have), else its choice name ("load-iae").
inline std::string ObjectiveLabel(design::TuningObjective v) {
  return v == design::TuningObjective::kSetpointIse ? "ISE" : ObjectiveName(v);
}
inline const std::string& TradeoffName(TradeoffChoice v) { return NameOf(kTradeoffs, v); }
inline const std::string& RealTypeName(design::RealType v) { return NameOf(kRealTypes, v); }
inline const std::string& InitialName(ident::InitialCondition v) {
  return NameOf(kInitialConditions, v);
}

}  // namespace identune::workflow

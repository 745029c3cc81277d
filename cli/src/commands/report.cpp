// identune report: report.html from the files of a run (models.json, gains.json,
// analysis.json and optionally run.json), as `identune run` writes it.
#include "identune/workflow/report.h"

#include <fmt/format.h>

#include <memory>
#include <string>

#include "atomic_file.h"
#include "commands.h"
#include "exit_codes.h"
#include "identune/workflow/read_file.h"
#include "identune/workflow/text_format.h"

namespace identune::cli {
namespace {

struct ReportOptions {
  std::string models, gains, analysis, run, out;
  bool force = false;
};

int RunReport(const ReportOptions& o) {
  RefuseToReplace(o.out, o.force);
  workflow::ReportInputs in;
  in.models_json = workflow::ReadFile(o.models);
  in.gains_json = workflow::ReadFile(o.gains);
  in.analysis_json = workflow::ReadFile(o.analysis);
  if (!o.run.empty()) in.run_json = workflow::ReadFile(o.run);
  WriteFileAtomically(o.out, workflow::BuildReport(in));
  fmt::print("wrote {}\n", o.out);
  return kSuccess;
}

}  // namespace

void AddReportCommand(CLI::App& app, Action& action) {
  auto o = std::make_shared<ReportOptions>();
  CLI::App* c = app.add_subcommand("report", "Build report.html from the files of a run");
  c->footer(workflow::Wrap(
      "One self-contained page (Plotly inlined, nothing fetched when it opens). run writes "
      "it itself; report rebuilds it from the files.\n\n"
      "Example:\n"
      "  identune report --models models.json --gains gains.json --analysis analysis.json "
      "--out report.html"));
  BeginGroup(*c, kInputGroup);
  c->add_option("--models", o->models, "models.json (identune fit)")->required();
  c->add_option("--gains", o->gains, "gains.json (identune tune)")->required();
  c->add_option("--analysis", o->analysis, "analysis.json (identune analyze)")->required();
  c->add_option("--run", o->run, "run.json (identune run), for the provenance section");
  AddOutputOptions(*c, o->out, o->force, "report.html to write")->required();
  c->callback([&action, o] { action = [o] { return RunReport(*o); }; });
}

}  // namespace identune::cli

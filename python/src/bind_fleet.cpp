// identune.fleet's C++ side (bindings.h): what `identune batch` computes, one recording at
// a time, for the Dask tasks of identune.fleet.fit_many. Private functions (underscore
// names): the plan of a batch source and a recording's computation are those of
// workflow/batch_recording.h, so that a row from a worker is the line batch writes
// into summary.jsonl, byte for byte.
//
// Options travel as batch's command-line arguments ("--max-delay-s=0.2", "--tune"): the
// plan turns the batch-wide ones and a manifest row's overrides into each recording's own
// list (its .batch.json options), which the worker reads back by the same settings
// (workflow/recording_settings.h).
#include <fmt/format.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bindings.h"
#include "identune/analysis/error.h"
#include "identune/workflow/batch_recording.h"
#include "recording.h"

namespace identune::python {

namespace py = pybind11;
using pybind11::literals::operator""_a;

namespace {

// The batch-wide settings of `args` (batch's options but SOURCE, --out, --jobs, --force),
// read and checked as `identune batch` reads and checks them (workflow::BatchSettingsOf:
// each option by the recording settings' names). @throws InvalidInput in batch's terms.
workflow::BatchSettings SettingsOf(const std::vector<std::string>& args) {
  return workflow::BatchSettingsOf(args);
}

// A recording's own arguments: the flags of the steps that run, then its effective options.
std::vector<std::string> ArgumentsOf(const workflow::BatchSettings& b,
                                     const workflow::BatchRecording& r) {
  std::vector<std::string> args;
  if (b.tune) args.emplace_back("--tune");
  if (b.exported) args.emplace_back("--export");
  for (const auto& [name, value] : r.effective.items()) {
    args.push_back(fmt::format("--{}={}", name, value.get<std::string>()));
  }
  return args;
}

// The recording `id` read from `file` (or given as `data`) with `args` as its own.
workflow::BatchRecording RecordingOf(const workflow::BatchSettings& b, const std::string& id,
                                     const std::string& file) {
  return workflow::Prepare(b, workflow::ManifestRow{0, id, file, {}}, "", "");
}

py::dict Result(const workflow::BatchSettings& b, const workflow::RecordingOutputs& o,
                bool results) {
  const auto text = [](const std::string& t) -> py::object {
    return t.empty() ? py::object(py::none()) : py::str(t);
  };
  py::dict d("row"_a = workflow::SummaryJsonLine(o.row, workflow::SummaryColumns(b.tune)),
             "failed"_a = o.failed);
  if (results) {
    d["models"] = text(o.models_json);
    d["gains"] = text(o.gains_json);
    d["header"] = text(o.header);
    d["header_json"] = text(o.header_json);
  }
  return d;
}

}  // namespace

void BindFleet(py::module_& m) {
  m.def(
      "_summary_columns", [](bool tune) { return workflow::SummaryColumns(tune); }, "tune"_a,
      "The columns of `identune batch`'s summary.csv (the keys of summary.jsonl), in order; "
      "with tune=True also the tuning's.");

  m.def(
      "_plan",
      [](const std::string& source, const std::vector<std::string>& args) {
        std::vector<std::tuple<std::string, std::string, std::vector<std::string>>> rows;
        workflow::BatchPlan plan;
        {
          py::gil_scoped_release release;
          const workflow::BatchSettings b = SettingsOf(args);
          plan = workflow::PlanBatch(b, source, "");
          for (const workflow::BatchRecording& r : plan.recordings) {
            rows.emplace_back(r.id, r.file, ArgumentsOf(b, r));
          }
        }
        py::list recordings;
        for (auto& [id, file, arguments] : rows) {
          recordings.append(py::dict("id"_a = id, "file"_a = file, "arguments"_a = arguments));
        }
        return py::dict("recordings"_a = recordings, "notes"_a = plan.notes);
      },
      "source"_a, "arguments"_a,
      "The recordings of `identune batch SOURCE [ARGUMENTS]`: SOURCE a manifest CSV or a "
      "folder, ARGUMENTS batch's options as command-line arguments (['--tune', "
      "'--max-delay-s=0.2']). Returns {'recordings': [{'id', 'file', 'arguments'}], 'notes': "
      "[...]}: each recording's own arguments (the batch's with its manifest row's "
      "overrides), and the notes batch prints. Raises InvalidInputError with batch's message "
      "for a bad option or manifest.");

  m.def(
      "_arguments",
      [](const std::vector<std::string>& args) {
        py::gil_scoped_release release;
        const workflow::BatchSettings b = SettingsOf(args);
        return ArgumentsOf(b, RecordingOf(b, "0", ""));
      },
      "arguments"_a,
      "A recording's own arguments for batch's options ARGUMENTS, without a manifest row: "
      "the options checked as batch checks them. Raises InvalidInputError.");

  m.def(
      "_compute_file",
      [](const std::string& id, const std::string& file, const std::vector<std::string>& args,
         const std::string& folder, bool results) {
        workflow::RecordingOutputs o;
        workflow::BatchSettings b;
        {
          py::gil_scoped_release release;
          b = SettingsOf(args);
          o = workflow::ComputeRecording(b, RecordingOf(b, id, file), folder.empty() ? id : folder);
        }
        return Result(b, o, results);
      },
      "id"_a, "file"_a, "arguments"_a, "folder"_a = "", "results"_a = false,
      "One recording as `identune batch` computes it into FOLDER (default: ID), writing "
      "nothing, on one thread, without the GIL. ARGUMENTS: the recording's own (from _plan). "
      "Returns {'row': its summary.jsonl line, 'failed': bool} and with results=True the "
      "texts 'models', 'gains', 'header', 'header_json' (None where not made). A failing "
      "recording is a row with status 'failed', never an exception.");

  m.def(
      "_compute_recording",
      [](const std::string& id, const PyRecording& recording, const std::vector<std::string>& args,
         const std::string& folder, bool results) {
        workflow::RecordingOutputs o;
        workflow::BatchSettings b;
        {
          py::gil_scoped_release release;
          b = SettingsOf(args);
          const workflow::RecordingData data{*recording.data, recording.name};
          o = workflow::ComputeRecording(b, RecordingOf(b, id, recording.name),
                                         folder.empty() ? id : folder, std::nullopt, &data);
        }
        return Result(b, o, results);
      },
      "id"_a, "recording"_a, "arguments"_a, "folder"_a = "", "results"_a = false,
      "As _compute_file for a Recording in memory: its name is the row's 'file', its sha256 "
      "is null.");
}

}  // namespace identune::python

// Fitting several structures (orders, zeros, integrators: process_structure.h) to the same
// experiments and comparing them the way an engineer
// would: fit % on estimation and validation data, information criteria, residual tests,
// and a recommended order with the reason.
//
//   ComparisonOptions options;                  // orders 1-3, last 30 % held out
//   const Comparison c = FitAndCompare({data}, options);
//   const ModelAssessment& best = c.models[c.selected_index];
//
// Validation. By default the last `validation_fraction` of every record is held out: the
// model is fitted on the head, then simulated through the whole record (pure simulation,
// infinite horizon) and scored on the tail. With explicit validation experiments those are
// scored instead, each with its own offset and initial level fitted with the dynamics fixed.
//
// Fit % is MATLAB `compare`'s 100 (1 - ||y - yhat|| / ||y - mean(y)||) (fit_metrics.h),
// criteria as information_criteria.h with p = the free parameters (dynamics, deadtime,
// offsets, estimated levels), residual tests as residual_analysis.h (lags 1..25, -25..25).
//
// Recommendation rule (kSelectionRule, stated for --help and models.json): the simplest
// candidate that no candidate with as many or more free parameters clearly beats, where
// "clearly beats" asks for strong evidence on the estimation data (BIC lower by more than
// 10), confirmed on the validation data (N_v ln(MSE ratio) > 10) and large enough to
// matter (validation MSE more than 2 % lower). Without validation data the BIC and the
// estimation MSE decide. Fits that did not converge are not recommended.
// Each structure is seeded from the fit of its ProcessStructure::Seed() when that one was
// fitted earlier in the list and converged.
//
// Candidates from the evidence (`auto`, AutoCandidates). No detector decides which families
// exist: every structure without a zero is a candidate (P1D-P3D and the integrating
// P0DI-P2DI; the zero structures join as below), and each also behind an input dead zone when the estimation input visits both
// a candidate zone and levels beyond it (AutoCandidates). With ComparisonOptions::screen a
// candidate the data cannot identify (a fit that refuses them: an integrator on an output
// that barely moves, a zone the data never leave) is left out with the refusal as its
// reason. Screening: on an estimation record longer than kScreenFactor (4) times
// kScreenSamples (5000), every candidate is first fitted on the first kScreenSamples samples
// of each record (the screening problem, which costs about one start stage of a fit), and
// only those that can still win are fitted on the whole record. A candidate is screened
// out when its screening MSE exceeds kScreenMseRatio (1.5) times the best candidate's (the
// rule would need a simpler model to be that much worse before choosing it, and none is),
// or when it extends a simpler candidate (its linear form, or the structure it is seeded
// from) and improves on its screening MSE by less than kScreenMinGain (1 %): the rule's
// "clearly beats" asks for 2 % on the validation data. To keep the screen cheap, a family
// is not continued past a lower order that fits 100 times worse than the best linear
// candidate so far, no zone is fitted behind a structure 1000 times worse, and a zone
// refused by a family's lower order is refused for its higher ones. A zero where the data
// support it: when the candidate the rule chooses is all-pole and linear and its residuals
// still follow the input (more than 5 of the 51 input cross-correlation lags outside the
// 99 % band), every all-pole linear candidate of as many poles or fewer is joined by its
// structure with a zero, fitted from it, and the rule decides again. Comparison::screened_out
// lists each candidate left out, with its reason.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "identune/ident/information_criteria.h"
#include "identune/ident/io_data.h"
#include "identune/ident/process_fit.h"
#include "identune/ident/residual_analysis.h"

namespace identune::ident {

/// The recommendation rule in one paragraph, for users (help text, models.json).
extern const char* const kSelectionRule;

struct ComparisonOptions {
  /// Fitted in this order, each once; a structure's Seed() may not come after it (within a
  /// family the orders increase). Default P1D, P2D, P3D.
  std::vector<analysis::ProcessStructure> structures = {
      {1, false, false}, {2, false, false}, {3, false, false}};
  /// Each structure is fitted once per entry, in this order: kNone linear, kSymmetric or
  /// kAsymmetric behind a dead zone (process_fit.h, seeded from the same structure's
  /// linear fit, which is made but not listed when kNone is absent). Default {kNone}; each
  /// form at most once. Beside kNone, a zone the data refuse (never entered, or never left)
  /// is left out into Comparison::screened_out with the refusal; without kNone it throws.
  std::vector<DeadZoneFit> deadzones = {DeadZoneFit::kNone};
  /// Share of each record held out for validation, in [0, 0.9]; 0: no validation. Ignored
  /// when validation experiments are given.
  double validation_fraction = 0.3;
  /// Fit options shared by every structure (ProcessFitOptions::structure and ::deadzone are
  /// set per fit; fit.deadzone must be kNone).
  ProcessFitOptions fit;
  /// Screen the candidates (above): leave out those the data do not identify, and on long
  /// records those that cannot win. Default false: every candidate is fitted, and a
  /// candidate that refuses the data throws.
  bool screen = false;

  bool IsValid(std::string* why) const;
};

struct ModelAssessment {
  analysis::ProcessStructure structure{};  ///< the structure fitted (also when the fit has no model)
  DeadZoneFit deadzone = DeadZoneFit::kNone;  ///< the dead-zone form asked for
  /// Without a model (!fit.IsSolutionUsable()) the scores below are NaN, absent or empty.
  ProcessFit fit;
  double fit_estimation_percent = 0.0;
  std::optional<double> fit_validation_percent;  ///< absent without validation data
  InformationCriteria criteria;                  ///< on estimation data
  ResidualTest residuals;                        ///< of the first experiment's estimation part
};

/// A candidate that was not fitted on the whole record, and why.
struct ScreenedOut {
  std::string label;  ///< CandidateLabel's: "P3D", "P1DI+DZ"
  analysis::ProcessStructure structure{};
  DeadZoneFit deadzone = DeadZoneFit::kNone;
  std::string reason;
};

struct Comparison {
  /// In the order of options.structures, each structure's forms in options.deadzones' order.
  std::vector<ModelAssessment> models;
  std::size_t selected_index = 0;
  std::string reason;                  ///< why that order was recommended
  std::size_t estimation_samples = 0;  ///< over all experiments
  std::size_t validation_samples = 0;
  std::vector<std::string> warnings;  ///< e.g. a poor best fit
  /// The candidates left out (screening, refusals), in the order of the options.
  std::vector<ScreenedOut> screened_out;
};

/// `auto`'s candidates for these experiments: `base` with its structures set to P1D, P2D,
/// P3D, P0DI, P1DI, P2DI, its dead-zone forms to {kNone, kAsymmetric} when the first
/// `estimation_samples` of the records (unset: all) hold at least kMinHoldSamples samples
/// with |u| at most a fifth of the input's reach max |u| and as many at least two fifths
/// (inside and beyond a candidate zone about 0), else {kNone}, and screen set.
ComparisonOptions AutoCandidates(const std::vector<IoData>& experiments, ComparisonOptions base,
                                 std::optional<std::size_t> estimation_samples = std::nullopt);

/// A candidate's name in reasons and warnings: its code, "+DZ" behind a dead zone ("P1D+DZ").
std::string CandidateLabel(const ModelAssessment& m);

/// Fits every structure (each from its seed structure's fit, else from the deadtime scan) and
/// compares them. @throws identune::InvalidInput for invalid options or data that cannot
/// identify anything (see FitProcessModel).
Comparison FitAndCompare(const std::vector<IoData>& experiments, const ComparisonOptions& options,
                         const std::vector<IoData>& validation = {});

}  // namespace identune::ident

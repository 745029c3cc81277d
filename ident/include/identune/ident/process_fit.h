// Fitting a process model (process_model.h: one of the nine structures of
// process_structure.h, all with deadtime) to recorded
// experiments by output-error least squares: the model is simulated on the recorded input
// (exact ZOH with fractional delay, zoh_kernel.h) and the squared difference with the
// recorded output is minimised by Ceres, with Jacobians by automatic differentiation.
//
//   ProcessFitOptions options;                         // P2D, deadtime <= 20 % record
//   const ProcessFit fit = FitProcessModel({data}, options);
//   if (fit.IsSolutionUsable()) use(*fit.model);       // fit.model->ToTransferFunction()
//
// Model:  y[k] = G(u)[k] + offset_e, per experiment e, where G starts at the steady state
// of a constant input level u_pre,e held before the record (the delay line holds it too):
//   P1D: K e^(-theta s)/(tau s + 1)
//   P2D: b0 e^(-theta s)/(s^2 + a1 s + a0)
//   P3D: b0 e^(-theta s)/(s^3 + a2 s^2 + a1 s + a0)
//   P1DZ, P2DZ, P3DZ: the same poles with the numerator b1 s + b0 (P1DZ: K (Tz s + 1)),
//     the zero in either half plane; P1DZ is biproper (a delayed direct feedthrough)
//   P0DI, P1DI, P2DI: K e^(-theta s)/s, K e^(-theta s)/(s (tau s + 1)),
//     b0 e^(-theta s)/(s (s^2 + a1 s + a0)), driven by v = u - u0 (analysis::InputMap)
// The dynamics (and theta, and u0) are shared by all experiments; offsets and levels are not.
//
// Integrating models. Any bias at an integrator's input makes its output ramp, so the input
// offset u0 is estimated with the dynamics (as MATLAB does for I models) and reported as
// the parameter "u0" with its standard deviation (in `parameters` and `covariance`). An
// integrator has no steady state under a constant non-zero v, so its initial condition is
// fixed: at rest with respect to v = 0 before the record (the pre-record input is u0,
// ExperimentFit::initial_input_level = u0) and the experiment's output offset is its
// initial output. The hypotheses estimate/steady/rest of InitialCondition collapse to that
// one: ProcessFitOptions::initial is not used, and ExperimentFit::initial reads kRest.
//
// Dead zone (ProcessFitOptions::deadzone). The linear part of any structure is driven by
// v = dz(u - u0) (input_map.h; u0 = 0 but for the integrating structures, whose u0 is
// estimated with the zone), the thresholds c_lo <= 0 <= c_hi estimated in the same Ceres
// problem as the dynamics and reported as the parameters "c_lo" and "c_hi" with their
// standard deviations (model_structures.h: the zone is exact in the cost, no smooth
// surrogate; the cost is continuous in the thresholds and smooth between recorded input
// values). The fit starts from the linear fit of the same structure, with the thresholds
// on a grid over the input range and the gain re-solved by least squares at each. A side
// of the zone counts as seen when at least kMinHoldSamples estimation samples lie beyond
// its threshold. Where the estimation input never reaches one side (it never goes below
// u0, or the asymmetric fit leaves too few samples below c_lo), that threshold is not
// identifiable: the zone is fitted symmetric, c_lo = -c_hi, DeadZone::assumed_symmetric
// is set and deadzone_note says so. Behind an integrator the zone is always symmetric about
// u0: the thresholds about u0 and u0 itself are three numbers for the zone's two edges in
// u, and an integrator holds still anywhere inside the zone, so u0 is taken as its centre.
//
// Stability by construction. The solver works on internal parameters that cannot leave
// the stable region: order 1 tau = e^p1; order 2 a1 = e^p1, a0 = e^p2; order 3 a2 = e^p1,
// a0 = e^p3, a1 = a0/a2 + e^p2 (Routh-Hurwitz: a2, a0 > 0 and a2 a1 > a0, exactly the
// stable cubics). The gain enters as the static gain K (b0 = K a0), theta in samples with
// bounds [0, max_delay]. A zero adds Tz (b1 = b0 Tz, any real: either half plane); an
// integrator keeps its lag's transform, K being the velocity gain, and adds u0 (any real).
// P1DZ's feedthrough reads the input sample ceil(theta/Ts) back, a step of the cost at
// every whole sample: each solve holds that sample, and a search moves it. Sampled through
// the hold, P1DZ's fractional deadtime trades against Tz within a sample (three numbers,
// c0 + c1 z^-1 over 1 - a z^-1, for four parameters): expect its covariance to be
// reported rank deficient. Reported values and standard deviations are mapped back (delta
// method). The covariance is ceres::Covariance's (J^T J)^-1, scaled by the residual
// variance SSR/(N - p); it is computed on a compact problem with the same normal matrix
// (streamed sample by sample), so a 10^6-sample record needs no dense copy of its Jacobian.
//
// The structures (their parameters, transforms, reports and starts) are defined once each
// in ident/src/model_structures.h.
//
// Deadtime is where local solvers fail, so the start is found globally: a scan over whole
// sample delays in [0, max_delay] with a linear first-order ARX fit at each, each scored by
// its true simulation error; Ceres then refines the best starts and keeps the best result.
// Beyond 200 samples of range the scan runs coarse to fine, at a cost independent of the
// range: block means of the records (q = range / 200 samples each) score 200 delays by a
// first-order ARX with a fractional delay, each finer level (q / 8) the delays around the
// best basins, down to the whole samples around each basin, which gives one start each.
// The starts are refined on a prefix (5000 samples, or four deadtimes); the winner then on
// the whole record by the same Levenberg-Marquardt strategy as Ceres' with the normal
// equations streamed, so a 10^7-sample record needs no Jacobian of its length.
// P0DI is started by a scan of the differenced output: y[k] - y[k-1] = K Ts (u[k-1-d] - u0),
// linear in (K Ts, K Ts u0) at each whole delay d, each candidate scored by its simulation.
// Every other structure is seeded from the fit of its ProcessStructure::Seed() (the
// structure below: an extra, faster pole; a lag with its zero at Tz = 0, at a slow
// left-half-plane guess and at a right-half-plane one taking half the deadtime), or, without
// a seed, from the scans lifted through the structures between. The
// whole procedure is deterministic: the same data and options give the same model.
//
// WARNING: closed-loop data (the input computed from the output by a controller) bias an
// output-error fit; identify from open-loop experiments.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "identune/analysis/process_model.h"
#include "identune/analysis/process_structure.h"
#include "identune/ident/io_data.h"

namespace identune::ident {

struct ProcessFit;

/// The work bound of one solve of a fit: at most this many evaluations of its cost (each
/// one simulation of the records it is solved on; process_fit.h). A fit makes a bounded
/// number of solves (ProcessFit::solves: per initial-condition hypothesis its refined
/// starts, for P1DZ its deadtime-sample moves, then one per refinement stage), so its work
/// is bounded by a multiple of its record's length whatever its start.
inline constexpr std::size_t kMaxEvaluationsPerSolve = 600;

/// How each experiment starts.
enum class InitialCondition {
  kEstimate,  ///< estimate the pre-record input level (default; falls back, see below)
  kSteady,    ///< steady state of the first input sample
  kRest,      ///< at rest: the output starts at the offset
};

/// Whether the plant is fitted behind an input dead zone (input_map.h, a Hammerstein
/// model: the linear part driven by v = dz(u), zero for c_lo <= u <= c_hi).
enum class DeadZoneFit {
  kNone,        ///< linear (default)
  kSymmetric,   ///< c_lo = -c_hi, one threshold estimated
  kAsymmetric,  ///< c_lo and c_hi estimated; symmetric where the data reach one side only
};

/// Optional robust loss on each residual (for recordings with outliers).
enum class RobustLoss { kNone, kHuber, kCauchy };

struct ProcessFitOptions {
  /// Which model to fit (process_structure.h), any of the nine; default P2D.
  analysis::ProcessStructure structure{2, false, false};
  /// An input dead zone in front of the structure (about u0 for an integrating one).
  DeadZoneFit deadzone = DeadZoneFit::kNone;
  /// Largest deadtime considered [s]; unset: 20 % of the shortest estimation record.
  std::optional<double> max_delay_s{};
  InitialCondition initial = InitialCondition::kEstimate;
  RobustLoss loss = RobustLoss::kNone;
  double loss_scale = 0.1;  ///< residual size [output unit] where the robust loss bends, > 0
  int max_iterations = 200;  ///< Ceres iterations per start, >= 1
  /// Threads that solve the initial-condition hypotheses (three with kEstimate, else one)
  /// side by side, >= 1. The result does not depend on it.
  int num_threads = 3;

  bool IsValid(std::string* why) const;
};

/// The inputs of one fit besides the data and the settings.
struct FitRequest {
  /// Samples of each experiment used for estimation: the first `estimation_samples`
  /// (unset: all), at least IoData::kMinSamples. The rest is validation data, scored by the
  /// caller.
  std::optional<std::size_t> estimation_samples{};
  /// A previous fit to start from instead of the deadtime scan: a usable fit of
  /// options.structure.Seed() (P1D seeds P2D and P1DZ, P2D seeds P3D and P2DZ, P3D seeds
  /// P3DZ, P0DI seeds P1DI, P1DI seeds P2DI) on the same experiments; with a dead zone, a
  /// fit of options.structure itself without one (unset: FitProcessModel makes that fit
  /// first). Not owned; read during the call only.
  const ProcessFit* seed = nullptr;
};

/// How a fit ended, as Ceres' Solver::Summary::termination_type.
enum class FitTermination {
  kConvergence,    ///< the solver's tolerances were met
  kNoConvergence,  ///< the iteration limit came first: the model is usable, maybe not optimal
  kFailure,        ///< the solver failed numerically: no model
  kNoStart,        ///< the deadtime scan found no usable start (e.g. a constant output): no model
};

/// "CONVERGENCE", "NO_CONVERGENCE", "FAILURE" or "NO_START".
std::string_view ToString(FitTermination termination);

/// One experiment's own parameters.
struct ExperimentFit {
  double output_offset = 0.0;
  double initial_input_level = 0.0;  ///< u_pre (u0 for an integrating model)
  std::optional<double> output_offset_stddev;
  std::optional<double> initial_input_level_stddev;
  InitialCondition initial = InitialCondition::kEstimate;  ///< the hypothesis used
};

/// A named model parameter with its standard deviation (std::nullopt when the covariance
/// could not be computed: a rank-deficient problem).
struct Parameter {
  std::string name;  ///< K, tau, Tz, b1, b0, a2, a1, a0, delay_s, u0
  double value = 0.0;
  std::optional<double> stddev;
};

struct ProcessFit {
  /// The fitted model; absent unless IsSolutionUsable() (then also `parameters`,
  /// `experiments` and `covariance` are empty).
  std::optional<analysis::ProcessModel> model;
  /// The model's, in the order of the header: P1D K, tau, delay_s; P2D b0, a1, a0, delay_s;
  /// P3D b0, a2, a1, a0, delay_s; P1DZ K, Tz, tau, delay_s; P2DZ, P3DZ b1 then P2D's, P3D's;
  /// P0DI K, delay_s, u0; P1DI K, tau, delay_s, u0; P2DI b0, a1, a0, delay_s, u0.
  std::vector<Parameter> parameters;
  /// Covariance of `parameters` (rows and columns in their order; its diagonal holds the
  /// squared standard deviations): the raw parameters' covariance carried over by the
  /// delta method. Empty when it could not be computed (a rank-deficient problem).
  std::vector<std::vector<double>> covariance;
  std::vector<ExperimentFit> experiments;  ///< one per input experiment
  FitTermination termination = FitTermination::kFailure;
  std::string message;                 ///< why the solver stopped, or what failed
  int iterations = 0;                  ///< over all refined starts
  int solves = 0;                      ///< solver runs (starts, moves, stages)
  /// Cost evaluations over all solves, at most solves * (kMaxEvaluationsPerSolve + 1).
  std::size_t evaluations = 0;
  double final_cost = 0.0;             ///< 1/2 sum of squared (loss-shaped) residuals
  double sum_squared_residuals = 0.0;  ///< plain SSR on the estimation samples
  std::size_t estimation_samples = 0;  ///< over all experiments
  /// The deadtime range searched, [0, max_delay_s] (ProcessFitOptions::max_delay_s or its
  /// default) [s].
  double max_delay_s = 0.0;
  int free_parameters = 0;             ///< p, for criteria and the variance estimate
  std::string initial_condition_note;  ///< which hypothesis won, and why
  /// With a dead zone: which thresholds the data see, and what was assumed (empty without).
  std::string deadzone_note;

  /// A model came out: kConvergence or kNoConvergence (as Ceres' IsSolutionUsable).
  bool IsSolutionUsable() const;
  std::string BriefReport() const;
};

/// Fits one structure. @throws identune::InvalidInput for invalid options (a structure not
/// among the nine: ProcessStructure::IsValid's message), no experiments, experiments with
/// different Ts, an input that never changes, an integrating structure on an output that
/// barely moves (within ten times its sample-to-sample scatter), an estimation record too
/// short for the deadtime scan, fewer than IoData::kMinSamples estimation samples, or a seed
/// without a model, of another structure than options.structure.Seed(), or on other
/// experiments; with a dead zone, also a seed that is not a linear fit of
/// options.structure, a fitted zone that covers the whole estimation input range (the data
/// never leave it: nothing identifies the plant), and one the data never enter (its
/// threshold would trade with the output offset).
/// Non-convergence and failure are reported in the result.
ProcessFit FitProcessModel(const std::vector<IoData>& experiments,
                           const ProcessFitOptions& options, const FitRequest& request = {});

/// The model's simulated output for a whole experiment, with the experiment's offset and
/// initial level from `fit` (index `experiment`): the recorded input through the model's
/// InputMap, from the steady state of the initial level (an integrating model: from rest,
/// v = 0). @throws identune::InvalidInput when the
/// fit has no model or no such experiment.
std::vector<double> SimulateFit(const ProcessFit& fit, std::size_t experiment, const IoData& data);

/// Every name that ProcessFit::parameters holds for some structure the fit knows, linear or
/// behind a dead zone, each once, from the structures' own definitions (a table's columns:
/// the CLI's batch summary). In a stable order: the time-constant form (K, tau, Tz), the
/// polynomial coefficients by descending power (b1, b0, a2, a1, a0), the deadtime, the input
/// map's (u0, c_lo, c_hi); a name of none of these after them, in the order the structures
/// are registered.
std::vector<std::string> ProcessParameterNames();

}  // namespace identune::ident

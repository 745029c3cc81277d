"""identune: system identification and refined-PID design with exact deadtime.

The pipeline of the ``identune`` command line, from Python, on NumPy arrays::

    import identune
    rec = identune.read("datasets/paper-servo/data.csv")
    result = identune.fit(rec)                     # auto's candidates; one recommended
    model = result.selected                        # e.g. 1778 e^(-0.0188 s)/(s^2 + ...)
    tuned = identune.tune(model, ms_limit=1.4)     # the paper's GA under an Ms limit
    loop = identune.analyze(model, tuned.gains)    # margins, Ms, Nyquist, step response
    header = identune.export_c(tuned, prefix="motor1")

Every function runs the very C++ step of the command of the same name (workflow/), with
the same defaults and checks: keyword arguments are the fields of the step's settings
struct (``identune._core.FitSettings`` ...; ``max_delay_s=0.2`` is the CLI's
``--max-delay-s 0.2``), checked by the rules the CLI checks its flags by, and a message
names the keyword (``max_delay_s: must be >= 0, got -1``). ``to_json()`` returns the exact
text the command writes with ``--out``. Quantities keep their textbook symbols (``Ms``,
``Ts``, ``Kp``); settings are snake case (``ms_limit``, ``kp_max``). The GIL is released
while C++ computes, so Python threads run fits and tunings in parallel. Errors raise :class:`InvalidInputError` (a
``ValueError``: bad arrays, files, options) or :class:`NumericalError` (a ``RuntimeError``:
no convergence, no feasible controller).
"""
import json as _json
import math as _math
import os as _os

import numpy as _np

from . import _core
from ._core import Gains, InvalidInputError, NumericalError, Recording, __version__

__all__ = [
    "Analysis", "Cauchy", "FitResult", "Gains", "Huber", "InvalidInputError", "Model",
    "NumericalError", "Recording", "TuneResult", "analyze", "export_c", "fit", "read", "tune",
    "__version__",
]


def __getattr__(name):
    # identune.fleet without an explicit import, loaded on first use: it imports pandas and
    # Dask, which the rest of the package does not need.
    if name == "fleet":
        import importlib
        return importlib.import_module(".fleet", __name__)
    raise AttributeError(f"module 'identune' has no attribute '{name}'")


# ---- options: keyword arguments as the settings structs' fields --------------------------

# The settings structs as new objects hold them: the keywords' defaults.
_FIT = _core.FitSettings()
_TUNE = _core.TuningSettings()
_ANALYZE = _core.AnalyzeOptions()
_EXPORT = _core.ExportOptions()


def _settings(kind, **values):
    """A new ``kind`` (one of the settings structs) with ``values`` set field by field: a
    keyword is the field of the same name, and a value of the wrong type is a TypeError that
    names it."""
    settings = kind()
    for name, value in values.items():
        try:
            setattr(settings, name, value)
        except TypeError:
            raise TypeError(f"{name}: expected {type(getattr(settings, name)).__name__}, "
                            f"got {value!r}") from None
    return settings


def _number(value):
    """An optional number keyword: None stays None (the setting's "not given")."""
    return None if value is None else float(value)


class _RobustLoss:
    _name = ""

    def __init__(self, scale):
        scale = float(scale)
        if not (scale > 0 and _math.isfinite(scale)):
            raise InvalidInputError(f"{type(self).__name__}: the scale must be a positive finite "
                                    f"number [output units], got {scale!r}")
        self._scale = scale

    scale = property(lambda self: self._scale, doc="the residual [output units] beyond which "
                                                   "the loss grows more slowly than a square")

    def __eq__(self, other):
        return type(self) is type(other) and self._scale == other._scale

    def __hash__(self):
        return hash((type(self).__name__, self._scale))

    def __repr__(self):
        return f"{type(self).__name__}({self._scale!r})"

    def _text(self):
        """The text FitSettings.robust_loss holds (the CLI's --robust-loss)."""
        return f"{self._name}:{self._scale!r}"


class Huber(_RobustLoss):
    """Huber's loss for ``fit(robust_loss=...)``: squares residuals up to ``scale`` [output
    units], grows linearly beyond (outliers weigh less than in least squares)."""
    _name = "huber"


class Cauchy(_RobustLoss):
    """Cauchy's loss for ``fit(robust_loss=...)``: ``scale^2 log(1 + (r/scale)^2)``, which
    all but ignores gross outliers."""
    _name = "cauchy"


# ---- recordings --------------------------------------------------------------------------

def read(path, input_column="u", output_column="y", time_column="time", Ts=None):
    """Reads a recording from a CSV or MATLAB ``.mat`` file, as every command does.

    ``input_column``, ``output_column``, ``time_column``: the column (CSV) or variable
    (``.mat``: ``NAME`` or ``NAME:K`` for column K of a matrix, from 1); ``Ts`` [s]: the
    sample time, needed when
    the file has no time column (a ``.mat`` file's variable ``Ts`` serves too). Returns a
    :class:`Recording` named by ``path``. Raises :class:`InvalidInputError` naming the
    file, line and column of what is wrong.
    """
    return _core._read(_os.fspath(path), input_column, output_column, time_column,
                       None if Ts is None else float(Ts))


def _recording(value, input_column="u", output_column="y", time_column="time"):
    """A Recording from a Recording, a path, or a pandas DataFrame with named columns: the
    time stamps are its column ``time``, else its index when that is numeric (a DataFrame
    indexed by time [s])."""
    if isinstance(value, Recording):
        return value
    if isinstance(value, (str, _os.PathLike)):
        return read(value, input_column, output_column, time_column)
    if hasattr(value, "columns") and hasattr(value, "to_numpy"):  # a pandas DataFrame
        time = time_column
        for column in (input_column, output_column):
            if column not in value.columns:
                raise InvalidInputError(
                    f"DataFrame: no column '{column}' (columns: {', '.join(map(str, value.columns))})")
        if time in value.columns:
            t = value[time].to_numpy()
        elif value.index.dtype.kind in "fiu":
            t = value.index.to_numpy()
        else:
            raise InvalidInputError(f"DataFrame: no column '{time}', and the index is not numeric "
                                    "time stamps [s]")
        return Recording(value[input_column].to_numpy(), value[output_column].to_numpy(), t=t,
                         name="<DataFrame>")
    raise TypeError(f"expected a Recording, a path or a pandas DataFrame, got {type(value).__name__}")


def _recordings(value, **columns):
    if isinstance(value, (list, tuple)):
        return [_recording(v, **columns) for v in value]
    return [_recording(value, **columns)]


# ---- models ------------------------------------------------------------------------------

class Model:
    """A plant: ``num/den e^(-delay_s s)`` (the deadtime exact), with the input
    characteristic in front of it when it has one (``input``: offset and dead zone).

    ``Model(num, den, delay_s)`` makes one from coefficients (highest power first); the
    models of a fit (:attr:`FitResult.models`) also carry what ``models.json`` records of
    them: ``structure``, ``parameters`` and ``stddev`` (dicts), ``covariance`` (an array
    in the order of ``covariance_parameters``), ``fit_percent`` (validation, else
    estimation), ``aic``, ``aicc``, ``bic``, ``fpe``, ``mse``, ``residuals`` and ``entry``
    (the whole models.json entry).
    """

    def __init__(self, num, den, delay_s=0.0, *, deadzone=None, offset=None):
        lower, upper = (None, None) if deadzone is None else deadzone
        self._plant = _core._Plant(num, den, float(delay_s), offset, lower, upper)
        self._fit = None
        self._index = None

    @classmethod
    def _of_fit(cls, result, index):
        model = cls.__new__(cls)
        model._fit = result._fit
        model._index = index
        model._result = result
        model._assessment = result._fit.assessment(index)
        model._plant = result._fit.plant(index) if model._assessment.has_model else None
        return model

    def _require_plant(self):
        if self._plant is None:
            raise NumericalError(f"{self.structure} has no model (its fit failed: "
                                 f"{self._assessment.solver_message})")
        return self._plant

    num = property(lambda self: self._require_plant().num, doc="numerator, highest power first")
    den = property(lambda self: self._require_plant().den, doc="denominator, highest power first")
    delay_s = property(lambda self: self._require_plant().delay_s, doc="deadtime [s]")

    def _field(name, doc):
        return property(lambda self: None if self._fit is None
                        else getattr(self._assessment, name), doc=doc)

    structure = _field("structure", "MATLAB's process-model code, e.g. 'P2D' (None: not fitted)")
    input = _field("input", "input offset and dead zone in front of the linear part, or None")
    parameters = _field("parameters", "fitted parameters by name (K, tau, delay_s, ...)")
    stddev = _field("stddev", "their standard deviations by name")
    aic = _field("aic", "Akaike's criterion on the estimation data")
    aicc = _field("aicc", "AIC corrected for small samples")
    bic = _field("bic", "the Bayesian criterion")
    fpe = _field("fpe", "Akaike's final prediction error")
    mse = _field("mse", "mean squared simulation error on the estimation data")
    residuals = _field("residuals", "residual whiteness and independence statistics")
    fit_percent = _field("fit_percent",
                         "fit % (MATLAB compare) on the validation data, else on the estimation data")
    covariance = _field("covariance",
                        "the fitted parameters' covariance (order: covariance_parameters), or None")
    covariance_parameters = _field("covariance_parameters",
                                   "the parameters of the covariance's rows, or None")
    del _field

    @property
    def entry(self):
        """The model's entry of models.json, as a dict (None: not of a fit)."""
        return None if self._fit is None else self._result.document["models"][self._index]

    def frequency_response(self, w):
        """G(j w) of the linear part at the frequencies ``w`` [rad/s], deadtime exact
        (``e^(-j w delay_s)``, no Padé): a complex array."""
        return self._require_plant().frequency_response(w)

    def simulate(self, u, Ts):
        """The response to ``u`` (held over each sample time ``Ts`` [s]: the exact ZOH
        discretisation, deadtime included) from rest, through the input characteristic."""
        return self._require_plant().simulate(u, float(Ts))

    def step(self, t):
        """The unit step response of the linear part at the times ``t`` = 0, Ts, 2 Ts, ...
        (exact at those times)."""
        return self._require_plant().step(t)

    def __repr__(self):
        if self._plant is None:
            return f"Model({self.structure}: no model)"
        name = f"{self.structure}: " if self.structure else ""
        return (f"Model({name}num={self.num.tolist()}, den={self.den.tolist()}, "
                f"delay_s={self.delay_s!r})")


class FitResult:
    """What ``identune fit`` computes: every candidate's :class:`Model` (``models``, in
    models.json's order), the recommended one (``selected``) and why (``recommendation``),
    the data and fit warnings, notes, and ``empirical_response``: the empirical frequency
    response (Welch, a dict
    of arrays: ``w`` [rad/s], ``response`` (complex), ``magnitude_db``, ``phase_deg``,
    ``coherence``, the band's ``magnitude_db_low/high`` and ``phase_deg_low/high``,
    ``reliable``; None when it could not be made, ``notes`` say why)."""

    def __init__(self, fit):
        self._fit = fit
        self._document = None
        self._models = None

    def to_json(self):
        """The text ``identune fit FILES --out models.json`` writes, byte for byte."""
        return self._fit.models_json

    @property
    def document(self):
        """models.json as a dict."""
        if self._document is None:
            self._document = _json.loads(self._fit.models_json)
        return self._document

    @property
    def models(self):
        if self._models is None:
            self._models = [Model._of_fit(self, i) for i in range(self._fit.size)]
        return self._models

    @property
    def selected(self):
        return self.models[self._fit.selected_index]

    recommendation = property(lambda self: self._fit.recommendation,
                              doc="why the selected model is recommended")
    warnings = property(lambda self: self._fit.warnings, doc="data and fit warnings")
    notes = property(lambda self: self._fit.notes, doc="notes of the fit")
    empirical_response = property(lambda self: self._fit.empirical,
                                  doc="the empirical frequency response (Welch), or None")

    @property
    def screened_out(self):
        """auto's candidates that were not fitted on the whole record, each a dict of
        ``candidate`` ("P1DI+DZ"), ``structure``, ``deadzone`` (bool) and ``reason``
        (models.json's ``screened_out``)."""
        return self.document["screened_out"]

    def __repr__(self):
        names = ", ".join(m.structure for m in self.models)
        return f"FitResult({names}; selected {self.selected.structure})"


def fit(recordings, structures="auto", validation_fraction=_FIT.validation_fraction,
        max_delay_s=_FIT.max_delay_s, initial=_FIT.initial, robust_loss=None, *, orders=None,
        deadzone=_FIT.deadzone, frf_segment=_FIT.frf_segment, validation=None,
        input_column="u", output_column="y", time_column="time"):
    """Fits process models with deadtime and recommends one (``identune fit``).

    ``recordings``: a :class:`Recording`, a path, a pandas DataFrame, or a list of them
    (several recordings share one model). ``structures``: "auto" (every structure without a
    zero, each with and without a dead zone when the input holds levels near 0 and beyond,
    as ``identune fit --help`` says) or codes such as ``["P2DZ", "P1DI"]``; ``orders``: the
    shorthand P{N}D, e.g. ``[1, 2, 3]``.
    ``validation_fraction``: the share of each record held out (its tail) for validation;
    ``validation``: recordings to validate on instead. ``max_delay_s``: the largest
    deadtime scanned [s] (default 20 % of the record). ``initial``: "estimate", "steady" or
    "rest". ``robust_loss``: None (least squares), ``Huber(scale)`` or ``Cauchy(scale)``.
    ``deadzone``: "auto", "none", "symmetric" or "asymmetric". ``frf_segment``: the Welch
    segment length of the empirical frequency response (0: the resolution rule).
    ``input_column``/``output_column``/``time_column``: the columns of paths and
    DataFrames. Returns a :class:`FitResult`.
    """
    columns = {"input_column": input_column, "output_column": output_column,
               "time_column": time_column}
    data = _recordings(recordings, **columns)
    validate = [] if validation is None else _recordings(validation, **columns)
    if isinstance(structures, str):
        structures = [structures]
    if robust_loss is not None and not isinstance(robust_loss, _RobustLoss):
        raise TypeError(f"robust_loss: expected None, identune.Huber(scale) or "
                        f"identune.Cauchy(scale), got {robust_loss!r}")
    settings = _settings(
        _core.FitSettings, structures=list(structures), orders=list(orders or []),
        validation_fraction=float(validation_fraction),
        max_delay_s=None if max_delay_s is None else float(max_delay_s), initial=initial,
        robust_loss="none" if robust_loss is None else robust_loss._text(), deadzone=deadzone,
        frf_segment=int(frf_segment))
    return FitResult(_core._fit(data, validate, settings))


# ---- tuning ------------------------------------------------------------------------------

class TuneResult:
    """What ``identune tune`` computes: ``gains`` (a :class:`Gains`, with its measurement
    filter ``filter_order`` and ``Tf``), the set-point ``ise``, the tuning's ``objective``
    (its name, e.g. "load-iae") and ``objective_value``, ``values`` (every objective on the
    nominal model: a dict of ``setpoint_ise``, ``setpoint_iae``, ``load_iae``, ``load_ise``,
    ``load_ie``), the loop's ``Ms``, ``Mt`` and ``Mks`` (the largest over the models; None
    where absent), the controller's sample time ``Ts`` [s], the baselines (SIMC, ..., a list
    of dicts with their gains, ISE, Ms, Mt, Mks, values and ``objective_value``), the
    warnings (active bounds), and ``tradeoff`` (None, or the front swept with
    ``tradeoff="ms"``/``"mks"``: a dict of ``limit``, ``points`` (each ``limit``,
    ``feasible``, ``objective``, ``Ms``, ``Mt``, ``Mks``, ``gains``) and ``chosen``, as
    gains.json's "tradeoff"). ``to_json()`` is the gains.json text."""

    def __init__(self, tuned):
        self._tuned = tuned

    gains = property(lambda self: self._tuned.gains)
    ise = property(lambda self: self._tuned.ise)
    objective = property(lambda self: self._tuned.objective)
    objective_value = property(lambda self: self._tuned.objective_value)
    values = property(lambda self: self._tuned.values)
    Ms = property(lambda self: self._tuned.Ms)
    Mt = property(lambda self: self._tuned.Mt)
    Mks = property(lambda self: self._tuned.Mks)
    tradeoff = property(lambda self: self._tuned.tradeoff)
    Ts = property(lambda self: self._tuned.Ts)
    warnings = property(lambda self: self._tuned.warnings)
    baselines = property(lambda self: self._tuned.baselines)

    def to_json(self):
        """The text ``identune tune --out gains.json`` writes, byte for byte."""
        return self._tuned.gains_json

    def __repr__(self):
        return f"TuneResult({self.gains!r}, ise={self.ise!r}, Ms={self.Ms!r})"


def tune(model, ms_limit=_TUNE.ms_limit, Ts=None, population=_TUNE.population,
         generations=_TUNE.generations, seed=_TUNE.seed, threads=_TUNE.threads, *,
         crossover=_TUNE.crossover, mutation=_TUNE.mutation,
         selective_pressure=_TUNE.selective_pressure, horizon_s=_TUNE.horizon_s,
         reference=_TUNE.reference, N=_TUNE.N, b_max=_TUNE.b_max, kp_max=None, ti_max=None,
         td_max=None, ms_loop=_TUNE.ms_loop, robust=False, robust_samples=_TUNE.robust_samples,
         robust_objective=_TUNE.robust_objective, polish=True, compare_paper=False,
         objective=_TUNE.objective, mt_limit=None, mks_limit=None,
         filter_order=_TUNE.filter_order, Tf=None, tf_max=None, tradeoff=_TUNE.tradeoff,
         tradeoff_points=_TUNE.tradeoff_points, order=None, model_name="models.json"):
    """Tunes the refined PID by the paper's genetic algorithm under an Ms limit
    (``identune tune``; Table 2's settings are the defaults).

    ``model``: a :class:`Model` (of a fit: with ``robust=True`` every model of that fit is
    tuned for at once, and the controller runs at the recording's Ts unless ``Ts`` is
    given), a ``Model(num, den, delay_s)``, or the path of a models.json or model file
    (``order`` picks an order of a models.json). ``model_name``: how gains.json names the
    model of a fit. ``ms_limit``: the largest allowed Ms (``--ms``). ``Ts`` [s]: the
    controller's sample time. ``objective``: "setpoint-ise" (Eq. 14), "setpoint-iae",
    "load-iae", "load-ise" or "load-ie" (``--objective``); ``mt_limit``, ``mks_limit``: the
    largest allowed Mt and Mks (``--mt``, ``--mks``; None: no limit); ``filter_order`` 0
    (none), 1 or 2: the measurement filter (``--filter``), ``Tf`` [s] its time constant fixed
    (None: tuned up to ``tf_max``); ``N``: the derivative filter (``--N``), a number
    (fixed) or "tune" (tuned with the gains in (2, 100), without a measurement filter; give
    ``mks_limit`` too, or the fastest derivative filter wins); ``tradeoff``: "none", "ms" or "mks", the front swept at
    ``tradeoff_points`` limits. The rest are the options of ``identune tune --help``, in
    snake_case. Returns a :class:`TuneResult`; raises
    :class:`NumericalError` when no feasible controller was found.
    """
    settings = _settings(
        _core.TuningSettings, ms_limit=float(ms_limit), population=int(population),
        generations=int(generations), crossover=float(crossover), mutation=float(mutation),
        selective_pressure=float(selective_pressure), seed=int(seed),
        Ts=None if Ts is None else float(Ts), horizon_s=float(horizon_s),
        reference=_os.fspath(reference), N=N if isinstance(N, str) else float(N),
        b_max=float(b_max),
        kp_max=_number(kp_max), ti_max=_number(ti_max), td_max=_number(td_max),
        ms_loop=ms_loop, robust=bool(robust),
        robust_samples=int(robust_samples), robust_objective=robust_objective,
        threads=int(threads), polish=bool(polish), compare_paper=bool(compare_paper),
        objective=objective, mt_limit=_number(mt_limit), mks_limit=_number(mks_limit),
        filter_order=int(filter_order), Tf=_number(Tf), tf_max=_number(tf_max),
        tradeoff=tradeoff, tradeoff_points=int(tradeoff_points))
    if isinstance(model, (str, _os.PathLike)):
        return TuneResult(_core._tune_file(_os.fspath(model), order, settings))
    if not isinstance(model, Model):
        raise TypeError(f"expected a Model or a path, got {type(model).__name__}")
    if model._fit is not None:
        return TuneResult(_core._tune_fit(model._fit, model._index, model_name, settings))
    return TuneResult(_core._tune_plant(model._plant, model_name, settings))


# ---- analysis ----------------------------------------------------------------------------

class Analysis:
    """What ``identune analyze`` computes, as objects over the C++ results (named as
    analysis.json's keys; None where the file writes null): ``loop`` (a ``LoopAnalysis``:
    the Nyquist verdict ``stable``, ``Ms``, ``Mt``, ``Mks`` = max |C S| (noise to control,
    None without gains), gain, phase and delay margins, every crossing), ``sampled_loop``
    (or None), ``plant`` (``Ku``, ``Tu_s``, ``w180_rad_per_s``), ``curves`` (``LoopCurves``:
    NumPy arrays of the frequency, Nyquist, Bode of L, |S| and |T| in dB),
    ``sampled_curves``, ``step_response`` (the closed loop's ``ise``, ``iae``,
    ``overshoot_percent``, ... and its series ``time_s``, ``r``, ``y``, ``u``, ``e``; None
    without gains), ``load_response`` (a ``LoadResponse``: the same loop with r = 0 and a
    unit step load at the plant input from t = 0, its ``ise``, ``iae``, ``ie`` = Ts sum e,
    which tends to -Ti/Kp, ``peak_abs_y``, ``peak_time_s`` and series ``time_s``, ``y``,
    ``u``, ``e``; None without gains) and ``open_loop_response`` (r/K fed in without the
    controller). The common numbers are attributes too; ``document`` is analysis.json as a
    dict."""

    def __init__(self, analysis):
        self._analysis = analysis
        self._document = None

    loop = property(lambda self: self._analysis.loop)
    sampled_loop = property(lambda self: self._analysis.sampled_loop)
    plant = property(lambda self: self._analysis.plant)
    curves = property(lambda self: self._analysis.curves)
    sampled_curves = property(lambda self: self._analysis.sampled_curves)
    step_response = property(lambda self: self._analysis.step_response)
    load_response = property(lambda self: self._analysis.load_response)
    open_loop_response = property(lambda self: self._analysis.open_loop_response)
    stable = property(lambda self: self.loop.stable)
    Ms = property(lambda self: self.loop.Ms)
    Mt = property(lambda self: self.loop.Mt)
    Mks = property(lambda self: self.loop.Mks)
    gain_margin = property(lambda self: self.loop.gain_margin)
    phase_margin_deg = property(lambda self: self.loop.phase_margin_deg)
    delay_margin_s = property(lambda self: self.loop.delay_margin_s)

    @property
    def document(self):
        """analysis.json as a dict."""
        if self._document is None:
            self._document = _json.loads(self._analysis.json)
        return self._document

    def to_json(self):
        """The text ``identune analyze --out analysis.json`` writes, byte for byte."""
        return self._analysis.json

    def __repr__(self):
        return (f"Analysis(stable={self.stable}, Ms={self.Ms!r}, "
                f"phase_margin_deg={self.phase_margin_deg!r})")


def analyze(model, gains=None, Ts=None, horizon_s=_ANALYZE.horizon_s, *, sampled=False,
            reference=None, noise_sd=_ANALYZE.noise_sd, seed=_ANALYZE.seed,
            load_disturbance=_ANALYZE.load_disturbance,
            load_disturbance_time_s=_ANALYZE.load_disturbance_time_s):
    """Nyquist stability, Ms/Mt/Mks, gain, phase and delay margins (deadtime exact) and
    the closed loop's set-point and load-disturbance responses (``identune analyze``).

    ``model``: a :class:`Model`; ``gains``: a :class:`Gains` or a :class:`TuneResult`
    (whose dead-zone compensator is used), None for L = G. ``Ts`` [s]: the simulated
    loop's sample time (default 0.001, or a TuneResult's); ``sampled``: also the sampled
    loop at Ts. Returns an :class:`Analysis`.
    """
    if not isinstance(model, Model):
        raise TypeError(f"expected a Model, got {type(model).__name__}")
    tuned = gains._tuned if isinstance(gains, TuneResult) else None
    if tuned is not None and Ts is None:
        Ts = tuned.Ts
    plain = tuned.gains if tuned is not None else gains
    if plain is not None and not isinstance(plain, Gains):
        raise TypeError(f"gains: expected Gains or a TuneResult, got {type(gains).__name__}")
    options = _settings(
        _core.AnalyzeOptions, Ts=_ANALYZE.Ts if Ts is None else float(Ts),
        horizon_s=float(horizon_s), sampled=bool(sampled),
        reference="" if reference is None else _os.fspath(reference), noise_sd=float(noise_sd),
        seed=int(seed), load_disturbance=float(load_disturbance),
        load_disturbance_time_s=float(load_disturbance_time_s))
    return Analysis(_core._analyze(model._require_plant(), plain, tuned, options))


# ---- export ------------------------------------------------------------------------------

def export_c(gains, Ts=None, real_type=_EXPORT.real_type, prefix=_EXPORT.prefix, *, umin=None,
             umax=None, Tt=None, model=None, output_format="c", source="gains.json"):
    """The C99 header (``output_format="json"``: the JSON for run-time loading) that runs
    exactly the simulated controller (``identune export``); ``real_type``: "float" or
    "double", the firmware's.

    ``gains``: a :class:`TuneResult` (its gains.json, provenance and dead-zone compensator,
    as ``export gains.json`` reads them; ``source`` names it in the header), a path to a
    gains file, or a :class:`Gains` (``Ts`` then required). ``model``: a :class:`Model`
    whose input characteristic sets the dead-zone compensator. Returns the text.
    """
    options = _settings(_core.ExportOptions, Ts=_number(Ts), real_type=real_type, prefix=prefix,
                        umin=_number(umin), umax=_number(umax), Tt=_number(Tt))
    if output_format not in ("c", "json"):
        raise InvalidInputError(f"output_format: '{output_format}' is not one of c, json")
    as_json = output_format == "json"
    if isinstance(gains, (str, _os.PathLike)):
        if model is not None:
            raise InvalidInputError("model: not with a gains file path (give the TuneResult)")
        path = _os.fspath(gains)
        return _core._export_file(path, options, as_json)
    plant = None if model is None else model._require_plant()
    if isinstance(gains, (TuneResult, Gains)):
        tuned = gains._tuned if isinstance(gains, TuneResult) else gains
        return _core._export(tuned, source, plant, options, as_json)
    raise TypeError(f"expected a TuneResult, Gains or a path, got {type(gains).__name__}")

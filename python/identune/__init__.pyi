# Type stubs of the package identune (python/identune/__init__.py), for editors and type
# checkers. The docstrings are in __init__.py.
import os
from typing import Any, Literal, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
PathLike = Union[str, os.PathLike[str]]
FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]

class InvalidInputError(ValueError): ...
class NumericalError(RuntimeError): ...

class Recording:
    def __init__(self, u: ArrayLike, y: ArrayLike, Ts: float | None = ..., *,
                 t: ArrayLike | None = ..., name: str = ...) -> None: ...
    @property
    def t(self) -> FloatArray: ...
    @property
    def u(self) -> FloatArray: ...
    @property
    def y(self) -> FloatArray: ...
    @property
    def Ts(self) -> float: ...
    @property
    def name(self) -> str: ...
    def __len__(self) -> int: ...

RecordingLike = Union[Recording, PathLike, Any]  # Any: a pandas DataFrame

def read(path: PathLike, input_column: str = ..., output_column: str = ...,
         time_column: str = ..., Ts: float | None = ...) -> Recording: ...

class Huber:
    def __init__(self, scale: float) -> None: ...
    @property
    def scale(self) -> float: ...

class Cauchy:
    def __init__(self, scale: float) -> None: ...
    @property
    def scale(self) -> float: ...

class Gains:
    def __init__(self, *, Kp: float, Ti: float, Td: float, b: float = ..., N: float = ...,
                 umin: float | None = ..., umax: float | None = ...,
                 Tt: float | None = ..., filter_order: int = ...,
                 Tf: float | None = ...) -> None: ...
    @property
    def Kp(self) -> float: ...
    @property
    def Ti(self) -> float: ...
    @property
    def Td(self) -> float: ...
    @property
    def b(self) -> float: ...
    @property
    def N(self) -> float: ...
    @property
    def umin(self) -> float | None: ...
    @property
    def umax(self) -> float | None: ...
    @property
    def Tt(self) -> float: ...
    @property
    def filter_order(self) -> int: ...
    @property
    def Tf(self) -> float | None: ...

class Model:
    entry: dict[str, Any] | None
    def __init__(self, num: ArrayLike, den: ArrayLike, delay_s: float = ..., *,
                 deadzone: tuple[float, float] | None = ...,
                 offset: float | None = ...) -> None: ...
    @property
    def num(self) -> FloatArray: ...
    @property
    def den(self) -> FloatArray: ...
    @property
    def delay_s(self) -> float: ...
    @property
    def structure(self) -> str | None: ...
    @property
    def input(self) -> dict[str, Any] | None: ...
    @property
    def parameters(self) -> dict[str, float | None] | None: ...
    @property
    def stddev(self) -> dict[str, float | None] | None: ...
    @property
    def covariance(self) -> FloatArray | None: ...
    @property
    def covariance_parameters(self) -> list[str] | None: ...
    @property
    def fit_percent(self) -> float | None: ...
    @property
    def aic(self) -> float | None: ...
    @property
    def aicc(self) -> float | None: ...
    @property
    def bic(self) -> float | None: ...
    @property
    def fpe(self) -> float | None: ...
    @property
    def mse(self) -> float | None: ...
    @property
    def residuals(self) -> dict[str, Any] | None: ...
    def frequency_response(self, w: ArrayLike) -> ComplexArray: ...
    def simulate(self, u: ArrayLike, Ts: float) -> FloatArray: ...
    def step(self, t: ArrayLike) -> FloatArray: ...

class FitResult:
    @property
    def models(self) -> list[Model]: ...
    @property
    def selected(self) -> Model: ...
    @property
    def recommendation(self) -> str: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def notes(self) -> list[str]: ...
    @property
    def empirical_response(self) -> dict[str, Any] | None: ...
    @property
    def screened_out(self) -> list[dict[str, Any]]: ...
    @property
    def document(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...

def fit(recordings: RecordingLike | Sequence[RecordingLike],
        structures: str | Sequence[str] = ..., validation_fraction: float = ...,
        max_delay_s: float | None = ...,
        initial: Literal["estimate", "steady", "rest"] = ...,
        robust_loss: Huber | Cauchy | None = ..., *, orders: Sequence[int] | None = ...,
        deadzone: Literal["auto", "none", "symmetric", "asymmetric"] = ...,
        frf_segment: int = ..., validation: RecordingLike | Sequence[RecordingLike] | None = ...,
        input_column: str = ..., output_column: str = ...,
        time_column: str = ...) -> FitResult: ...

class TuneResult:
    @property
    def gains(self) -> Gains: ...
    @property
    def ise(self) -> float: ...
    @property
    def objective(self) -> str: ...
    @property
    def objective_value(self) -> float: ...
    @property
    def values(self) -> dict[str, float | None]: ...
    @property
    def Ms(self) -> float: ...
    @property
    def Mt(self) -> float | None: ...
    @property
    def Mks(self) -> float | None: ...
    @property
    def tradeoff(self) -> dict[str, Any] | None: ...
    @property
    def Ts(self) -> float: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def baselines(self) -> list[dict[str, Any]]: ...
    def to_json(self) -> str: ...

def tune(model: Model | PathLike, ms_limit: float = ..., Ts: float | None = ...,
         population: int = ..., generations: int = ..., seed: int = ..., threads: int = ..., *,
         crossover: float = ..., mutation: float = ..., selective_pressure: float = ...,
         horizon_s: float = ..., reference: PathLike = ..., N: float = ..., b_max: float = ...,
         kp_max: float | None = ..., ti_max: float | None = ..., td_max: float | None = ...,
         ms_loop: Literal["continuous", "sampled"] = ..., robust: bool = ...,
         robust_samples: int = ..., robust_objective: Literal["max", "mean"] = ...,
         polish: bool = ..., compare_paper: bool = ...,
         objective: Literal["setpoint-ise", "setpoint-iae", "load-iae", "load-ise",
                            "load-ie"] = ...,
         mt_limit: float | None = ..., mks_limit: float | None = ...,
         filter_order: Literal[0, 1, 2] = ..., Tf: float | None = ...,
         tf_max: float | None = ..., tradeoff: Literal["none", "ms", "mks"] = ...,
         tradeoff_points: int = ..., order: int | None = ...,
         model_name: str = ...) -> TuneResult: ...

# The result objects of analyze (identune._core, over the C++ structs; None: null in
# analysis.json).
class GainCrossing:
    frequency_rad_per_s: float
    phase_margin_deg: float
    delay_margin_s: float

class PhaseCrossing:
    frequency_rad_per_s: float
    gain_margin: float

class LoopAnalysis:
    stable: bool
    encirclements: int
    open_loop_rhp_poles: int
    closed_loop_rhp_poles: int | None
    neutral: bool
    Ms: float | None
    Ms_frequency_rad_per_s: float | None
    Mt: float | None
    Mt_frequency_rad_per_s: float | None
    Mks: float | None
    Mks_frequency_rad_per_s: float | None
    gain_margin: float | None
    gain_margin_db: float | None
    phase_crossover_rad_per_s: float | None
    phase_margin_deg: float | None
    gain_crossover_rad_per_s: float | None
    delay_margin_s: float | None
    gain_crossings: list[GainCrossing]
    phase_crossings: list[PhaseCrossing]

class LoopCurves:
    frequency_rad_per_s: FloatArray
    nyquist_real: FloatArray
    nyquist_imag: FloatArray
    loop_magnitude_db: FloatArray
    loop_phase_deg: FloatArray
    sensitivity_db: FloatArray
    complementary_sensitivity_db: FloatArray

class UltimateGain:
    Ku: float | None
    Tu_s: float | None
    w180_rad_per_s: float | None

class StepResponse:
    diverges: bool
    ise: float | None
    iae: float | None
    overshoot_percent: float | None
    rise_time_s: float | None
    settling_time_s: float | None
    time_s: FloatArray
    r: FloatArray
    y: FloatArray
    u: FloatArray
    e: FloatArray

class LoadResponse:
    diverges: bool
    ise: float | None
    iae: float | None
    ie: float | None
    peak_abs_y: float | None
    peak_time_s: float | None
    time_s: FloatArray
    y: FloatArray
    u: FloatArray
    e: FloatArray

class Analysis:
    @property
    def loop(self) -> LoopAnalysis: ...
    @property
    def sampled_loop(self) -> LoopAnalysis | None: ...
    @property
    def plant(self) -> UltimateGain: ...
    @property
    def curves(self) -> LoopCurves: ...
    @property
    def sampled_curves(self) -> LoopCurves | None: ...
    @property
    def step_response(self) -> StepResponse | None: ...
    @property
    def load_response(self) -> LoadResponse | None: ...
    @property
    def open_loop_response(self) -> StepResponse | None: ...
    @property
    def document(self) -> dict[str, Any]: ...
    @property
    def stable(self) -> bool: ...
    @property
    def Ms(self) -> float | None: ...
    @property
    def Mt(self) -> float | None: ...
    @property
    def Mks(self) -> float | None: ...
    @property
    def gain_margin(self) -> float | None: ...
    @property
    def phase_margin_deg(self) -> float | None: ...
    @property
    def delay_margin_s(self) -> float | None: ...
    def to_json(self) -> str: ...

def analyze(model: Model, gains: Gains | TuneResult | None = ..., Ts: float | None = ...,
            horizon_s: float = ..., *, sampled: bool = ..., reference: PathLike | None = ...,
            noise_sd: float = ..., seed: int = ..., load_disturbance: float = ...,
            load_disturbance_time_s: float = ...) -> Analysis: ...

def export_c(gains: TuneResult | Gains | PathLike, Ts: float | None = ...,
             real_type: Literal["float", "double"] = ..., prefix: str = ..., *,
             umin: float | None = ..., umax: float | None = ..., Tt: float | None = ...,
             model: Model | None = ..., output_format: Literal["c", "json"] = ...,
             source: str = ...) -> str: ...

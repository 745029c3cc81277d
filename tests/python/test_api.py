"""The API's surface: the stub (__init__.pyi) lists what the package defines with the
same parameters, and the keyword defaults are the CLI's (as its --help prints them)."""
import ast
import inspect
import re
from pathlib import Path

import pytest

import identune

STUB = Path(identune.__file__).with_name("__init__.pyi")


def _stub_functions():
    tree = ast.parse(STUB.read_text())
    return {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}, \
        {n.name for n in tree.body if isinstance(n, ast.ClassDef)}


def test_the_stub_declares_every_public_name():
    functions, classes = _stub_functions()
    assert set(identune.__all__) - {"__version__"} <= set(functions) | classes


@pytest.mark.parametrize("name", ["read", "fit", "tune", "analyze", "export_c"])
def test_the_stub_has_the_functions_parameters(name):
    functions, _ = _stub_functions()
    stub = functions[name].args
    stub_names = [a.arg for a in stub.args + stub.kwonlyargs]
    assert stub_names == list(inspect.signature(getattr(identune, name)).parameters)


def _cli_defaults(cli, command):
    """{"--ms": "1.4", ...}: the defaults `identune COMMAND --help` shows."""
    text = cli(command, "--help").stdout
    return dict(re.findall(r"^\s+(--[\w-]+)\s[^=\n]*=(\S+)", text, re.M))


# Each keyword argument and the CLI flag it is.
TUNE_FLAGS = {"ms_limit": "--ms", "population": "--population", "generations": "--generations",
              "crossover": "--crossover", "mutation": "--mutation",
              "selective_pressure": "--selective-pressure", "seed": "--seed",
              "horizon_s": "--horizon-s", "reference": "--reference", "N": "--N",
              "b_max": "--b-max", "ms_loop": "--ms-loop", "robust_objective": "--robust-objective",
              "threads": "--threads", "objective": "--objective", "tradeoff": "--tradeoff",
              "tradeoff_points": "--tradeoff-points"}
FIT_FLAGS = {"validation_fraction": "--validation-fraction", "initial": "--initial",
             "robust_loss": "--robust-loss", "deadzone": "--deadzone", "frf_segment": "--frf-segment",
             "input_column": "--input", "output_column": "--output", "time_column": "--time"}


@pytest.mark.parametrize("command, function, flags", [
    ("tune", identune.tune, TUNE_FLAGS), ("fit", identune.fit, FIT_FLAGS)])
def test_keyword_defaults_are_the_clis(cli, command, function, flags):
    defaults = _cli_defaults(cli, command)
    parameters = inspect.signature(function).parameters
    for keyword, flag in flags.items():
        mine, theirs = parameters[keyword].default, defaults[flag]
        if mine is None:  # None: the command's default, "none" for robust_loss
            assert theirs == "none", keyword
        elif isinstance(mine, str):
            assert mine == theirs, keyword
        else:
            assert float(mine) == float(theirs), keyword


# Python that reads like Python: no builtin shadowed by a keyword, no name both a method
# and a property across the result types, the quantities by their textbook symbols.
SHADOWED = {"input", "type", "format", "filter", "map", "range", "sum", "min", "max", "id"}


@pytest.mark.parametrize("name", ["read", "fit", "tune", "analyze", "export_c"])
def test_no_keyword_shadows_a_builtin(name):
    assert not SHADOWED & set(inspect.signature(getattr(identune, name)).parameters)


def test_no_name_is_a_method_of_one_type_and_a_property_of_another():
    methods, properties = set(), set()
    for cls in (identune.Model, identune.FitResult, identune.TuneResult, identune.Analysis):
        for name, member in vars(cls).items():
            if name.startswith("_"):
                continue
            (properties if isinstance(member, property) else methods).add(name)
    assert not methods & properties


def test_ms_is_spelt_Ms_as_a_quantity_and_ms_limit_as_a_setting():
    assert "Ms" in vars(identune.TuneResult) and "Ms" in vars(identune.Analysis)
    assert "ms" not in vars(identune.TuneResult)
    assert "ms_limit" in inspect.signature(identune.tune).parameters


# The keywords are the fields of the step's settings struct (workflow/), with its defaults.
SETTINGS = [
    (identune.fit, identune._core.FitSettings,
     {"recordings", "validation", "input_column", "output_column", "time_column",
      "robust_loss", "structures", "orders"}),
    (identune.tune, identune._core.TuningSettings, {"model", "order", "model_name", "Ts",
                                                    "kp_max", "ti_max", "td_max", "robust",
                                                    "polish", "compare_paper"}),
    (identune.analyze, identune._core.AnalyzeOptions, {"model", "gains", "Ts", "sampled",
                                                       "reference"}),
    (identune.export_c, identune._core.ExportOptions, {"gains", "model", "output_format",
                                                       "source", "Ts", "umin", "umax", "Tt"}),
]


@pytest.mark.parametrize("function, settings, others", SETTINGS)
def test_every_keyword_is_a_field_of_the_steps_settings_with_its_default(function, settings,
                                                                         others):
    fields = {name for name in dir(settings) if not name.startswith("_")}
    defaults = settings()
    for name, parameter in inspect.signature(function).parameters.items():
        if name in others:
            # A keyword that selects the input, or whose None is the struct's "not given".
            continue
        assert name in fields, name
        assert parameter.default == getattr(defaults, name), name
    # And the other way round: every field is a keyword.
    assert fields <= set(inspect.signature(function).parameters), \
        fields - set(inspect.signature(function).parameters)


@pytest.mark.parametrize("call, message", [
    (lambda m: identune.tune(m, population=1), "^population: must be in \\[2, 100000\\], got 1$"),
    (lambda m: identune.tune(m, kp_max=-1), "^kp_max: must be > 0, got -1$"),
    (lambda m: identune.tune(m, ms_loop="discrete"),
     "^ms_loop: 'discrete' is not one of continuous, sampled$"),
    (lambda m: identune.analyze(m, noise_sd=-1), "^noise_sd: must be >= 0, got -1$"),
    (lambda m: identune.export_c(identune.Gains(Kp=1, Ti=1, Td=0), Ts=0.001, real_type="half"),
     "^real_type: 'half' is not one of float, double$"),
    (lambda m: identune.export_c(identune.Gains(Kp=1, Ti=1, Td=0), Ts=-1.0),
     "^Ts: must be > 0, got -1$"),
])
def test_a_broken_setting_is_refused_naming_the_keyword_before_any_work(call, message):
    model = identune.Model([1778.0], [1.0, 81.15, 1813.0], 0.0188)
    with pytest.raises(identune.InvalidInputError, match=message):
        call(model)


def test_the_cli_refuses_the_same_setting_by_the_same_rule(cli):
    """One rule per setting: the CLI's flag and Python's keyword read the same words."""
    model = Path(__file__).resolve().parents[2] / "datasets" / "paper-servo" / "model.json"
    r = cli("tune", "--model", model, "--population", "1", check=False)
    assert r.returncode == 1
    assert "--population: must be in [2, 100000], got 1" in r.stderr

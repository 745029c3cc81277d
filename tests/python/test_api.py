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
TUNE_FLAGS = {"ms": "--ms", "population": "--population", "generations": "--generations",
              "crossover": "--crossover", "mutation": "--mutation",
              "selective_pressure": "--selective-pressure", "seed": "--seed",
              "horizon_s": "--horizon-s", "reference": "--reference", "N": "--N",
              "b_max": "--b-max", "ms_loop": "--ms-loop", "robust_objective": "--robust-objective",
              "threads": "--threads"}
FIT_FLAGS = {"validation_fraction": "--validation-fraction", "initial": "--initial",
             "robust_loss": "--robust-loss", "deadzone": "--deadzone", "frf_segment": "--frf-segment",
             "input": "--input", "output": "--output", "time": "--time"}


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

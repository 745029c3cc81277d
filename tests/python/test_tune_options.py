"""identune.tune's options beyond the paper (the objective, the measurement filter, the Mt
and Mks limits, the trade-off front): the keywords are the CLI's flags, the result carries
their values, and Gains carry the filter.

Reference values: the paper's identified model G(s) = 1778/(s^2 + 81.15 s + 1813)
e^(-0.0188 s) (Hsieh & Chang 2014, Eq. 8); the CLI's own gains.json for the same settings;
|C/(1 + G C)| evaluated here with NumPy for the Mks limit.
"""
import json
import pickle

import numpy as np
import pytest

import identune

PAPER = '{"num": [1778], "den": [1, 81.15, 1813], "delay_s": 0.0188}'
SMALL = {"population": 30, "generations": 30, "horizon_s": 1.0}
SMALL_FLAGS = ["--population", "30", "--generations", "30", "--horizon-s", "1"]
MKS = 2.0


@pytest.fixture(scope="module")
def model_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("tune_options") / "model.json"
    path.write_text(PAPER)
    return path


@pytest.fixture(scope="module")
def filtered(model_file):
    return identune.tune(model_file, objective="load-iae", filter_order=2, mks_limit=MKS, **SMALL)


def _mks(gains, w):
    """max |C/(1 + G C)| on the grid w, C the refined PID's feedback path with its filter
    (refined_pid.h), G the paper's plant with its exact deadtime."""
    s = 1j * w
    g = 1778.0 / (s**2 + 81.15 * s + 1813.0) * np.exp(-0.0188 * s)
    c = gains.Kp * (1 + 1 / (gains.Ti * s) + gains.Td * s)
    tf = gains.Tf * s
    c = c / (tf**2 + np.sqrt(2) * tf + 1)
    return np.max(np.abs(c / (1 + g * c)))


def test_the_new_keywords_give_the_clis_gains_json_byte_for_byte(filtered, model_file, cli,
                                                                  tmp_path):
    out = tmp_path / "gains.json"
    cli("tune", "--model", model_file, "--objective", "load-iae", "--filter", "2", "--mks",
        str(MKS), *SMALL_FLAGS, "--out", out)
    assert filtered.to_json() == out.read_text()


def test_the_result_carries_the_objective_filter_and_peaks(filtered):
    doc = json.loads(filtered.to_json())
    assert filtered.objective == "load-iae" == doc["objective"]["name"]
    assert filtered.objective_value == doc["objective"]["value"]
    assert filtered.values == doc["objective"]["values"]
    assert filtered.values["load_iae"] == pytest.approx(filtered.objective_value, rel=1e-12)
    assert filtered.ise == doc["objective"]["ise"] == filtered.values["setpoint_ise"]
    assert (filtered.Mt, filtered.Mks) == (doc["Mt"], doc["Mks"])
    assert filtered.gains.filter_order == 2 == doc["filter_order"]
    assert filtered.gains.Tf == doc["Tf"] and filtered.gains.Tf > 0
    assert filtered.gains.b == 1.0  # a load objective does not tune b
    assert filtered.tradeoff is None
    simc = next(b for b in filtered.baselines if b["key"] == "simc")
    assert simc["objective_value"] == simc["values"]["load_iae"]
    assert {"Mt", "Mks"} <= set(simc)


def test_the_mks_limit_holds_on_an_independent_grid(filtered):
    w = np.logspace(-3, 5, 200001)
    grid = _mks(filtered.gains, w)
    assert grid <= MKS * (1 + 1e-9)
    assert grid == pytest.approx(filtered.Mks, rel=1e-4)


def test_the_tradeoff_front_is_the_tunings_own_at_its_limit(model_file):
    t = identune.tune(model_file, tradeoff="ms", tradeoff_points=3, population=30,
                      generations=30, horizon_s=0.5)
    front = t.tradeoff
    assert front["limit"] == "ms" and len(front["points"]) == 3
    assert [p["limit"] for p in front["points"]] == pytest.approx([1.1, 1.4, 2.6], abs=1e-12)
    middle = front["points"][1]
    assert middle["feasible"] and middle["gains"].Kp == t.gains.Kp
    assert middle["objective"] == t.objective_value
    assert front["chosen"] == {"limit": 1.4, "value": t.Ms, "objective": t.objective_value}
    assert all(p["Ms"] <= p["limit"] for p in front["points"] if p["feasible"])
    assert json.loads(t.to_json())["tradeoff"]["points"][2]["Kp"] == front["points"][2]["gains"].Kp


def test_a_tuned_n_gives_the_clis_gains_json_and_holds_the_mks_limit(model_file, cli, tmp_path):
    tuned = identune.tune(model_file, N="tune", mks_limit=6.0, **SMALL)
    out = tmp_path / "gains.json"
    cli("tune", "--model", model_file, "--N", "tune", "--mks", "6", *SMALL_FLAGS, "--out", out)
    assert tuned.to_json() == out.read_text()
    doc = json.loads(tuned.to_json())
    assert doc["N_tuned"] is True and doc["N"] == tuned.gains.N != 10.0
    assert doc["bounds"]["N"] == [2.0, 100.0]
    # |C/(1 + G C)| on a dense grid, C with the tuned derivative filter Td s/(1 + Td/N s).
    w = np.logspace(-3, 6, 200001)
    s = 1j * w
    g = 1778.0 / (s**2 + 81.15 * s + 1813.0) * np.exp(-0.0188 * s)
    k = tuned.gains
    c = k.Kp * (1 + 1 / (k.Ti * s) + k.Td * s / (1 + k.Td / k.N * s))
    assert np.max(np.abs(c / (1 + g * c))) <= 6.0 * (1 + 1e-9)


@pytest.mark.parametrize("keywords, message", [
    ({"Tf": 0.01}, r"^Tf: needs a measurement filter \(filter_order 1 or 2\)$"),
    ({"tf_max": 0.01}, r"^tf_max: needs a measurement filter \(filter_order 1 or 2\)$"),
    ({"N": "auto"}, r"^N: 'auto' is neither a number nor 'tune'$"),
    ({"N": "tune", "filter_order": 2},
     r"^N: is tuned only without a measurement filter \(filter_order\): with one N does not "
     r"act$"),
    ({"mt_limit": 0.5}, r"^mt_limit: must be >= 1, got 0.5$"),
    ({"mks_limit": -1}, r"^mks_limit: must be > 0, got -1$"),
    ({"filter_order": 3}, r"^filter_order: must be in \[0, 2\], got 3$"),
    ({"objective": "ise"},
     r"^objective: 'ise' is not one of setpoint-ise, setpoint-iae, load-iae, load-ise, load-ie$"),
    ({"tradeoff": "mt"}, r"^tradeoff: 'mt' is not one of none, ms, mks$"),
    ({"tradeoff_points": 1}, r"^tradeoff_points: must be in \[2, 1000\], got 1$"),
])
def test_a_broken_new_setting_is_refused_naming_the_keyword(keywords, message):
    model = identune.Model([1778.0], [1.0, 81.15, 1813.0], 0.0188)
    with pytest.raises(identune.InvalidInputError, match=message):
        identune.tune(model, **keywords)


def test_gains_carry_the_filter_through_pickle_and_export():
    plain = identune.Gains(Kp=1.0, Ti=0.5, Td=0.01)
    assert (plain.filter_order, plain.Tf) == (0, None)
    g = identune.Gains(Kp=1.0, Ti=0.5, Td=0.01, filter_order=2, Tf=0.004)
    assert (g.filter_order, g.Tf) == (2, 0.004)
    assert "filter_order=2, Tf=0.004" in repr(g)
    back = pickle.loads(pickle.dumps(g))
    assert (back.Kp, back.Tt, back.umin, back.filter_order, back.Tf) == (1.0, g.Tt, None, 2, 0.004)
    limited = pickle.loads(pickle.dumps(identune.Gains(Kp=1.0, Ti=0.5, Td=0.0, umin=-2, umax=3)))
    assert (limited.umin, limited.umax, limited.filter_order) == (-2.0, 3.0, 0)
    exported = json.loads(identune.export_c(g, Ts=0.001, real_type="double",
                                            output_format="json"))
    # Backward Euler with p = Tf/Ts = 4 (refined_pid.h): f0 = 1/(p^2 + sqrt(2) p + 1).
    p = 4.0
    assert exported["coefficients"]["filter_order"] == 2
    assert exported["coefficients"]["f0"] == pytest.approx(1 / (p * p + np.sqrt(2) * p + 1),
                                                           rel=1e-15)
    assert exported["gains"]["Tf"] == 0.004
    with pytest.raises(identune.InvalidInputError, match="Tf: needs filter_order 1 or 2"):
        identune.Gains(Kp=1.0, Ti=0.5, Td=0.01, Tf=0.004)
    with pytest.raises(identune.InvalidInputError, match="filter_order 1 or 2 needs Tf"):
        identune.Gains(Kp=1.0, Ti=0.5, Td=0.01, filter_order=1)

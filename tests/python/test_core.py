"""The Python API against the CLI on the same files (number for number, to_json() byte for
byte), against closed forms, and on bad input.

Reference values: the paper's identified model G(s) = 1778/(s^2 + 81.15 s + 1813)
e^(-0.0188 s) (Hsieh & Chang 2014, Eq. 8), and the CLI's own outputs on the same data.
"""
import csv
import pickle
import sys
import threading
import time

import numpy as np
import pytest

import identune


@pytest.fixture(scope="module")
def paper(paper_csv):
    return identune.read(paper_csv)


@pytest.fixture(scope="module")
def paper_fit(paper):
    return identune.fit(paper)


@pytest.fixture(scope="module")
def cli_files(tmp_path_factory, cli, paper_csv):
    """models.json, gains.json, analysis.json and the header as the CLI writes them."""
    d = tmp_path_factory.mktemp("cli")
    files = {name: d / name for name in ("models.json", "gains.json", "analysis.json", "pid.h")}
    cli("fit", paper_csv, "--out", files["models.json"])
    cli("tune", "--model", files["models.json"], "--out", files["gains.json"])
    cli("analyze", "--model", files["models.json"], "--pid", files["gains.json"], "--out",
        files["analysis.json"])
    cli("export", files["gains.json"], "--out", files["pid.h"])
    return files


# ---- read --------------------------------------------------------------------------------

def test_read_returns_the_file_columns_exactly(paper, paper_csv):
    with open(paper_csv) as f:
        rows = [r for r in csv.DictReader(line for line in f if not line.startswith("#"))]
    assert len(paper) == len(rows)
    # float() of the CSV text is the same correctly rounded double as the C++ reader's.
    np.testing.assert_array_equal(paper.u, [float(r["u"]) for r in rows])
    np.testing.assert_array_equal(paper.y, [float(r["y"]) for r in rows])
    np.testing.assert_array_equal(paper.t, [float(r["time"]) for r in rows])
    assert paper.Ts == pytest.approx(0.001, rel=1e-9)
    assert paper.name.endswith("data.csv")


def test_recording_arrays_are_read_only_views(paper):
    assert not paper.u.flags.writeable
    with pytest.raises(ValueError):
        paper.u[0] = 1.0
    assert paper.u.base is not None  # a view of the C++ recording, not a copy


def test_recording_pickles(paper):
    back = pickle.loads(pickle.dumps(paper))
    np.testing.assert_array_equal(back.y, paper.y)
    assert back.Ts == paper.Ts and back.name == paper.name


# ---- fit: the CLI's numbers and text -----------------------------------------------------

def test_fit_to_json_is_byte_identical_to_the_cli(paper_fit, cli_files):
    assert paper_fit.to_json() == cli_files["models.json"].read_text()


def test_fit_recovers_the_papers_model(paper_fit):
    m = paper_fit.selected
    assert m.structure == "P2D"
    # The paper's Eq. 8 model, within 1 % (coefficients) and 0.5 ms (deadtime).
    assert m.num[0] == pytest.approx(1778, rel=0.01)
    assert m.den.tolist() == pytest.approx([1.0, 81.15, 1813], rel=0.01)
    assert m.delay_s == pytest.approx(0.0188, abs=5e-4)
    assert m.fit_percent > 95
    # Its static gain 1778/1813 = 0.9807 and poles -40.575 +- 14.50j (natural frequency
    # sqrt(1813) = 42.58 rad/s, damping 81.15/(2 * 42.58) = 0.953), within 1 %: from the
    # coefficients of the fitted transfer function, not from its named parameters.
    assert m.num[-1] / m.den[-1] == pytest.approx(1778 / 1813, rel=0.01)
    poles = np.sort_complex(np.roots(m.den))
    assert poles == pytest.approx(np.sort_complex(np.roots([1.0, 81.15, 1813])), rel=0.01)
    # auto's candidates: the all-pole ones first, then the integrating root (its higher
    # orders and every dead zone are left out, each with its reason).
    assert [x.structure for x in paper_fit.models] == ["P1D", "P2D", "P3D", "P0DI"]
    assert {out["candidate"] for out in paper_fit.screened_out} == {
        "P1D+DZ", "P2D+DZ", "P3D+DZ", "P0DI+DZ", "P1DI", "P1DI+DZ", "P2DI", "P2DI+DZ"}
    assert all(out["reason"] for out in paper_fit.screened_out)
    assert "P2D" in paper_fit.recommendation


# The parameters each structure estimates on the paper's record (initial state at rest, not
# estimated): its own, the deadtime and the output offset.
ESTIMATED = {"P1D": ["K", "tau", "delay_s", "output_offset"],
             "P2D": ["b0", "a1", "a0", "delay_s", "output_offset"],
             "P3D": ["b0", "a2", "a1", "a0", "delay_s", "output_offset"],
             "P0DI": ["K", "u0", "delay_s", "output_offset"]}


def test_fit_models_numbers_agree_with_an_independent_simulation(paper, paper_fit):
    """Each model's mse, fit percentages and criteria against values computed here: the
    model simulated from rest over the whole record (Model.simulate, the exact ZOH
    response, through its input offset) plus its output offset; the default split holds
    out the last 30 % (model_comparison.h), so the first 7001 of 10001 samples estimate.
    Fit % is MATLAB compare's 100 (1 - |y - y_model| / |y - mean y|); the criteria are
    Akaike's and Schwarz's as Ljung (System Identification, 1999) and MATLAB's aic and fpe
    pages state them: with V the estimation mse and d the estimated parameters,
    AIC = N ln V + 2 d + N (ln 2 pi + 1), BIC = N ln V + d ln N + N (ln 2 pi + 1),
    AICc = AIC + 2 d (d + 1)/(N - d - 1), FPE = V (1 + d/N)/(1 - d/N)."""
    assert len(paper) == 10001
    n = 7001
    y = paper.y

    def fit_percent(measured, simulated):
        return 100 * (1 - np.linalg.norm(measured - simulated)
                      / np.linalg.norm(measured - measured.mean()))

    assert [m.structure for m in paper_fit.models] == list(ESTIMATED)
    for m in paper_fit.models:
        simulated = m.simulate(paper.u, paper.Ts) + m.parameters["output_offset"]
        v = np.mean((y[:n] - simulated[:n]) ** 2)
        assert m.mse == pytest.approx(v, rel=1e-9), m.structure
        f = m.entry["fit_percent"]
        assert f["estimation"] == pytest.approx(fit_percent(y[:n], simulated[:n]), abs=1e-9)
        assert f["validation"] == pytest.approx(fit_percent(y[n:], simulated[n:]), abs=1e-9)
        d = len(ESTIMATED[m.structure])
        likelihood = n * np.log(v) + n * (np.log(2 * np.pi) + 1)
        assert m.aic == pytest.approx(likelihood + 2 * d, rel=1e-9), m.structure
        assert m.bic == pytest.approx(likelihood + d * np.log(n), rel=1e-9), m.structure
        assert m.aicc == pytest.approx(likelihood + 2 * d + 2 * d * (d + 1) / (n - d - 1),
                                       rel=1e-9), m.structure
        assert m.fpe == pytest.approx(v * (1 + d / n) / (1 - d / n), rel=1e-9), m.structure


def test_fit_models_parameters_agree_with_their_coefficients(paper_fit):
    """The named parameters (models.json's) against the transfer function the fit built
    (Model.num, .den, .delay_s, from the C++ plant): the static gain b0/a0 = K, the pole
    -1/tau of the first order, the integrator's gain, the polynomial coefficients; and each
    standard deviation against the square root of its covariance's diagonal."""
    by = {m.structure: m for m in paper_fit.models}
    first = by["P1D"]
    assert first.num[-1] / first.den[-1] == pytest.approx(first.parameters["K"], rel=1e-12)
    assert np.roots(first.den) == pytest.approx([-1 / first.parameters["tau"]], rel=1e-12)
    integrating = by["P0DI"]
    assert integrating.den.tolist() == [1.0, 0.0]  # a pole at s = 0
    assert integrating.num[-1] == pytest.approx(integrating.parameters["K"], rel=1e-12)
    assert integrating.input == {"offset": integrating.parameters["u0"]}
    for structure, order in (("P2D", 2), ("P3D", 3)):
        m = by[structure]
        p = m.parameters
        assert m.num.tolist() == pytest.approx([p["b0"]], rel=1e-12)
        assert m.den.tolist() == pytest.approx(
            [1.0] + [p[f"a{k}"] for k in range(order - 1, -1, -1)], rel=1e-12)
    for m in paper_fit.models:
        assert m.delay_s == pytest.approx(m.parameters["delay_s"], rel=1e-12)
        if m.covariance is not None:
            sd = np.sqrt(np.diag(m.covariance))
            assert sd == pytest.approx([m.stddev[q] for q in m.covariance_parameters], rel=1e-12)


def test_fit_empirical_frequency_response_matches_models_json(paper_fit, cli_files):
    import json
    frf = json.loads(cli_files["models.json"].read_text())["frequency_response"]["empirical"]
    e = paper_fit.empirical_response
    assert e is not None
    # The same estimate as the file's, bin for bin (the file's numbers round-trip).
    assert e["w"].tolist() == frf["frequency_rad_per_s"]
    assert [m if np.isfinite(m) else None for m in e["magnitude_db"]] == frf["magnitude_db"]
    assert e["reliable"].tolist() == [bool(r) for r in frf["reliable"]]
    assert e["response"].dtype == np.complex128
    # As in the paper's Fig. 12: at the reliable bins the P2D model's magnitude lies in the
    # estimate's 95 % band almost everywhere (30 of 32 bins here; asserted: 85 %), the
    # first-order model's mostly outside it (6 of 32; asserted: under half).
    w, reliable = e["w"], e["reliable"]

    def inside(model):
        g = 20 * np.log10(np.abs(model.frequency_response(w[reliable])))
        return np.mean((g >= e["magnitude_db_low"][reliable]) & (g <= e["magnitude_db_high"][reliable]))
    assert inside(paper_fit.selected) >= 0.85
    assert inside(paper_fit.models[0]) < 0.5


def test_fit_accepts_a_dataframe_and_a_path(paper, paper_csv, paper_fit):
    pd = pytest.importorskip("pandas")
    frame = pd.DataFrame({"time": paper.t, "u": paper.u, "y": paper.y})
    by_frame = identune.fit(frame)
    assert by_frame.selected.num.tolist() == paper_fit.selected.num.tolist()
    assert by_frame.selected.delay_s == paper_fit.selected.delay_s
    by_index = identune.fit(frame.set_index("time"))
    assert by_index.selected.num.tolist() == paper_fit.selected.num.tolist()
    assert identune.fit(paper_csv).to_json() == paper_fit.to_json()
    with pytest.raises(identune.InvalidInputError, match="DataFrame: no column 'speed'"):
        identune.fit(frame, output_column="speed")


# ---- models: closed forms ----------------------------------------------------------------

def test_frequency_response_equals_the_closed_form_with_exact_deadtime():
    m = identune.Model([1778.0], [1.0, 81.15, 1813.0], 0.0188)
    w = np.logspace(-1, 3, 200)
    s = 1j * w
    expected = 1778.0 / (s**2 + 81.15 * s + 1813.0) * np.exp(-0.0188 * s)
    np.testing.assert_allclose(m.frequency_response(w), expected, rtol=1e-12)


def test_simulate_and_step_equal_the_first_order_closed_form():
    K, tau, theta, Ts = 2.0, 0.05, 0.01, 0.001  # theta = 10 samples
    m = identune.Model([K], [tau, 1.0], theta)
    t = np.arange(500) * Ts
    # Step at t = 0 through the exact ZOH: y(kTs) = K (1 - exp(-(kTs - theta)/tau)).
    expected = np.where(t > theta, K * (1 - np.exp(-(t - theta) / tau)), 0.0)
    np.testing.assert_allclose(m.step(t), expected, atol=1e-12)
    np.testing.assert_allclose(m.simulate(np.ones(500), Ts), expected, atol=1e-12)


def test_step_takes_the_times_a_recording_may_have_and_refuses_a_gap():
    m = identune.Model([2.0], [0.05, 1.0], 0.01)
    t = np.arange(500) * 0.001
    jittered = t + np.where(np.arange(500) % 2 == 1, 2e-6, 0.0)  # steps off by 0.2 %,
    jittered[-1] = t[-1]  # as IoData allows; the same mean step, so the same Ts
    np.testing.assert_array_equal(m.step(jittered), m.step(t))
    gap = t.copy()
    gap[300:] += 0.0005  # one step of 1.5 Ts
    with pytest.raises(identune.InvalidInputError, match=r"not uniformly spaced at t\[300\]"):
        m.step(gap)


def test_simulate_goes_through_the_dead_zone():
    m = identune.Model([1.0], [0.1, 1.0], 0.0, deadzone=(-1.0, 1.0))
    y = m.simulate(np.full(2000, 3.0), 0.001)
    assert y[-1] == pytest.approx(2.0, rel=1e-6)  # dz(3) = 3 - 1


# ---- tune, analyze, export: the CLI's text -----------------------------------------------

@pytest.fixture(scope="module")
def paper_tune(paper_fit, cli_files):
    return identune.tune(paper_fit.selected, model_name=str(cli_files["models.json"]))


def test_tune_to_json_is_byte_identical_to_the_cli(paper_tune, cli_files):
    assert paper_tune.to_json() == cli_files["gains.json"].read_text()


def test_tune_of_a_models_json_path_is_byte_identical_too(cli_files):
    assert identune.tune(cli_files["models.json"]).to_json() == cli_files["gains.json"].read_text()


def test_tune_result_numbers(paper_tune, cli_files):
    import json
    g = json.loads(cli_files["gains.json"].read_text())
    assert isinstance(paper_tune.gains, identune.Gains)
    assert (paper_tune.gains.Kp, paper_tune.gains.Ti, paper_tune.gains.Td, paper_tune.gains.b) \
        == (g["Kp"], g["Ti"], g["Td"], g["b"])
    assert paper_tune.ise == g["objective"]["ise"] and paper_tune.Ms == g["Ms"]
    assert paper_tune.Ms <= 1.4 + 1e-9
    assert {b["key"] for b in paper_tune.baselines} == set(g["baselines"])


def test_analyze_to_json_is_byte_identical_to_the_cli(paper_fit, paper_tune, cli_files):
    a = identune.analyze(paper_fit.selected, paper_tune)
    assert a.to_json() == cli_files["analysis.json"].read_text()
    assert a.stable and a.Ms == pytest.approx(1.4, abs=1e-6)
    assert a.curves.frequency_rad_per_s.dtype == np.float64
    # The Nyquist curve is 1 + L's distance to -1: its minimum is 1/Ms.
    distance = np.hypot(a.curves.nyquist_real + 1, a.curves.nyquist_imag)
    assert distance.min() == pytest.approx(1 / a.Ms, rel=1e-3)


def _same(attribute, value):
    """An attribute of the result objects against analysis.json's value for its key."""
    if isinstance(attribute, np.ndarray):
        return not attribute.flags.writeable and np.array_equal(attribute, np.array(value))
    return attribute == value


@pytest.mark.parametrize("sampled", [False, True])
def test_analysis_attributes_are_what_analysis_json_writes(paper_fit, paper_tune, sampled):
    """The objects are the C++ structs, not the parsed file; the file is written from the
    same structs by another path (analysis_file.cpp), so every key is checked against it."""
    a = identune.analyze(paper_fit.selected, paper_tune, sampled=sampled)
    d = a.document
    loops = [(a.loop, d["loop"])] + ([(a.sampled_loop, d["sampled_loop"])] if sampled else [])
    if not sampled:
        assert a.sampled_loop is None and d["sampled_loop"] is None and a.sampled_curves is None
    for loop, doc in loops:
        for key, value in doc.items():
            if key == "crossings":
                assert [(c.frequency_rad_per_s, c.phase_margin_deg, c.delay_margin_s)
                        for c in loop.gain_crossings] == [
                    (c["frequency_rad_per_s"], c["phase_margin_deg"], c["delay_margin_s"])
                    for c in value["gain"]]
                assert [(c.frequency_rad_per_s, c.gain_margin) for c in loop.phase_crossings] == [
                    (c["frequency_rad_per_s"], c["gain_margin"]) for c in value["phase"]]
            elif key != "largest_listed_gain_margin":
                assert _same(getattr(loop, key), value), key
    for curves, doc in [(a.curves, d["curves"])] + (
            [(a.sampled_curves, d["sampled_curves"])] if sampled else []):
        for key, value in doc.items():
            assert _same(getattr(curves, key), value), key
    for key, value in d["plant"].items():
        assert _same(getattr(a.plant, key), value), key
    for response, doc in [(a.step_response, d["step"]),
                          (a.open_loop_response, d["step"]["without_controller"])]:
        assert response.diverges == doc.get("diverges", False)
        for key in ("ise", "iae", "overshoot_percent", "rise_time_s", "settling_time_s"):
            assert _same(getattr(response, key), doc.get(key)), key
        for key, value in doc.get("series", {}).items():
            assert _same(getattr(response, key), value), key
    load, doc = a.load_response, d["load_response"]
    assert load.diverges == doc.get("diverges", False)
    for key in ("ise", "iae", "ie", "peak_abs_y", "peak_time_s"):
        assert _same(getattr(load, key), doc[key]), key
    for key, value in doc["series"].items():
        assert _same(getattr(load, key), value), key
    # The arrays outlive the Analysis they came from (they keep the C++ result alive).
    y = a.step_response.y
    del a
    assert y.shape == (len(d["step"]["series"]["y"]),) and np.array_equal(y, d["step"]["series"]["y"])


def test_export_c_is_byte_identical_to_the_cli(paper_tune, cli_files):
    header = identune.export_c(paper_tune, source=str(cli_files["gains.json"]))
    assert header == cli_files["pid.h"].read_text()
    assert identune.export_c(cli_files["gains.json"]) == header


def test_papers_gains_export_and_analyze():
    g = identune.Gains(Kp=1.5396, Ti=0.5203, Td=0.01808, b=1.6685)
    assert (g.Kp, g.Ti, g.Td, g.b, g.N) == (1.5396, 0.5203, 0.01808, 1.6685, 10.0)
    header = identune.export_c(g, Ts=0.001, prefix="motor1")
    assert "motor1_pid_step" in header
    a = identune.analyze(identune.Model([1778.0], [1.0, 81.15, 1813.0], 0.0188), g)
    assert a.stable


def test_load_response_rejects_the_load_and_integrates_to_minus_Ti_over_Kp():
    """The paper's loop with a unit step load at the plant input and r = 0: y returns to 0,
    u settles at -1 against the load, and the integral's identity (Kp Ts/Ti) sum e = -1
    gives IE = Ts sum e -> -Ti/Kp; 10 s leave 6e-6 of it in the tail of the loop's slow
    mode (y(10 s) = 2.4e-6), hence 1e-5."""
    g = identune.Gains(Kp=1.5396, Ti=0.5203, Td=0.01808, b=1.6685)
    model = identune.Model([1778.0], [1.0, 81.15, 1813.0], 0.0188)
    load = identune.analyze(model, g, horizon_s=10.0).load_response
    assert not load.diverges and load.time_s.shape == (10000,)
    assert abs(load.y[-1]) < 1e-5 and load.u[-1] == pytest.approx(-1.0, abs=1e-5)
    assert np.array_equal(load.e, -load.y)
    assert load.ie == pytest.approx(-0.5203 / 1.5396, rel=1e-5)
    assert load.ise == pytest.approx(0.001 * np.sum(load.y ** 2), rel=1e-12)
    assert load.peak_abs_y == np.abs(load.y).max()
    assert load.peak_time_s == load.time_s[np.abs(load.y).argmax()]
    assert identune.analyze(model).load_response is None


def test_mks_is_the_peak_of_the_noise_to_control_gain():
    """Mks = sup |C/(1 + C G)| from C and G written out here: without a filter the
    supremum is the limit Kp (1 + N) as w -> inf, which a grid to 1e8 rad/s meets within
    1e-9; the search is at least that high and not above the limit."""
    g = identune.Gains(Kp=1.5396, Ti=0.5203, Td=0.01808, b=1.6685)
    a = identune.analyze(identune.Model([1778.0], [1.0, 81.15, 1813.0], 0.0188), g)
    w = np.logspace(-4, 8, 200001)
    s = 1j * w
    C = 1.5396 * (1 + 1 / (0.5203 * s) + 0.01808 * s / (1 + 0.01808 * s / 10))
    G = 1778 / (s ** 2 + 81.15 * s + 1813) * np.exp(-0.0188 * s)
    grid = np.abs(C / (1 + C * G)).max()
    assert a.Mks == a.loop.Mks
    assert grid * (1 - 1e-12) <= a.Mks <= 1.5396 * 11 * (1 + 1e-12)
    assert a.Mks == pytest.approx(grid, rel=1e-9)
    assert a.loop.Mks_frequency_rad_per_s is None  # the limit w -> inf: null in the file


# ---- errors ------------------------------------------------------------------------------

def _recording(u, y=None, Ts=0.01):
    return identune.Recording(u, np.ones(20) if y is None else y, Ts)


@pytest.mark.parametrize("u, message", [
    (np.r_[np.ones(5), np.nan, np.ones(14)], "u[5] is nan"),
    (np.ones((4, 5)), "one-dimensional array, got shape (4, 5)"),
    (np.ones(20) * 1j, "dtype complex128 is not a real number type"),
    (np.array(["a"] * 20), "is not a real number type"),
    (np.ones(20, dtype=bool), "dtype bool is not a real number type"),
    (object(), "dtype object is not a real number type"),
])
def test_bad_arrays_raise_invalid_input_with_the_rule(u, message):
    with pytest.raises(identune.InvalidInputError) as e:
        _recording(u)
    assert message in str(e.value)
    assert isinstance(e.value, ValueError)


def test_non_contiguous_and_integer_arrays_are_converted():
    base = np.arange(40, dtype=float)
    view = _recording(base[::2], np.arange(20, dtype=np.int32))
    np.testing.assert_array_equal(view.u, base[::2])
    np.testing.assert_array_equal(view.y, np.arange(20.0))


def test_errors_of_files_and_options_carry_the_cli_messages(tmp_path, paper):
    with pytest.raises(identune.InvalidInputError, match="missing.csv: cannot open"):
        identune.read(tmp_path / "missing.csv")
    bad = tmp_path / "bad.csv"
    bad.write_text("time,u,y\n0,1,2\n0.1,1,oops\n")
    with pytest.raises(identune.InvalidInputError, match=r"bad.csv:3: column 'y'"):
        identune.read(bad)
    # A message names the keyword, not the command's flag.
    with pytest.raises(identune.InvalidInputError, match="^max_delay_s: must be >= 0") as error:
        identune.fit(paper, max_delay_s=-1.0)
    assert "--" not in str(error.value)
    with pytest.raises(identune.InvalidInputError, match="^ms_limit: ") as error:
        identune.tune(identune.Model([1.0], [1.0, 1.0], 0.1), ms_limit=0.5)
    assert "--ms" not in str(error.value)
    with pytest.raises(identune.InvalidInputError, match="^real_type: "):
        identune.export_c(identune.Gains(Kp=1, Ti=1, Td=0), Ts=0.01, real_type="half")
    with pytest.raises(identune.InvalidInputError, match="output_format: 'h' is not one of c"):
        identune.export_c(identune.Gains(Kp=1, Ti=1, Td=0), Ts=0.01, output_format="h")


def test_the_robust_loss_is_a_typed_value(paper, paper_csv, cli, tmp_path):
    with pytest.raises(TypeError, match="robust_loss: expected None, identune.Huber"):
        identune.fit(paper, robust_loss="huber:0.1")
    with pytest.raises(identune.InvalidInputError, match="Huber: the scale must be a positive"):
        identune.Huber(0.0)
    assert identune.Huber(0.1) == identune.Huber(0.1) != identune.Cauchy(0.1)
    # Huber(0.05) is the CLI's --robust-loss huber:0.05, byte for byte, and not least squares.
    by_value = identune.fit(paper_csv, structures="P2D", robust_loss=identune.Huber(0.05))
    cli("fit", paper_csv, "--structures", "P2D", "--robust-loss", "huber:0.05", "--out",
        tmp_path / "huber.json")
    assert by_value.to_json() == (tmp_path / "huber.json").read_text()
    assert by_value.to_json() != identune.fit(paper_csv, structures="P2D").to_json()


def test_absent_output_limits_are_none():
    g = identune.Gains(Kp=1, Ti=1, Td=0)
    assert g.umin is None and g.umax is None
    limited = identune.Gains(Kp=1, Ti=1, Td=0, umin=-2.0, umax=3.0)
    assert (limited.umin, limited.umax) == (-2.0, 3.0)


def test_an_infeasible_tuning_raises_numerical_error():
    unstable = identune.Model([1.0], [1.0, -10.0], 1.0)  # e^(-s)/(s - 10): no PID stabilises it
    with pytest.raises(identune.NumericalError, match="no stable controller") as e:
        identune.tune(unstable, population=10, generations=5)
    assert isinstance(e.value, RuntimeError)


# ---- the GIL -----------------------------------------------------------------------------

def _counts_during(work):
    """How far a counting thread advances while `work` runs on another thread. With the
    switch interval made huge, no thread is ever preempted: the counter can advance only
    when the working thread gives the GIL up, which a C++ call does if and only if the
    binding releases it. So a held GIL leaves the count unchanged across the call, exactly,
    whatever the speed of the machine."""
    count, stop, seen = [0], threading.Event(), {}

    def counter():
        while not stop.is_set():
            count[0] += 1
            time.sleep(0)  # releases the GIL, so the working thread can take it back

    def worker():
        seen["before"] = count[0]
        work()
        seen["after"] = count[0]

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1000.0)
    try:
        counting, working = threading.Thread(target=counter), threading.Thread(target=worker)
        counting.start()
        working.start()
        working.join()
        stop.set()
        counting.join()
    finally:
        sys.setswitchinterval(interval)
    return seen["after"] - seen["before"]


def test_the_gil_is_released_while_a_fit_runs(paper):
    settings = identune._core.FitSettings()
    settings.structures = ["P2D"]
    assert _counts_during(lambda: identune._core._fit([paper], [], settings)) > 0
    # The control: pure Python work of similar length holds the GIL, and the count stays.
    assert _counts_during(lambda: sum(range(3_000_000))) == 0


def test_the_gil_is_released_while_a_tuning_runs():
    model = identune.Model([1778.0], [1.0, 81.15, 1813.0], 0.0188)
    assert _counts_during(lambda: identune.tune(model, population=20, generations=20)) > 0


def test_threads_fit_in_parallel_with_the_same_results(paper, paper_fit):
    from concurrent.futures import ThreadPoolExecutor
    with ThreadPoolExecutor(2) as pool:
        results = list(pool.map(lambda _: identune.fit(paper).to_json(), range(2)))
    assert results == [paper_fit.to_json()] * 2


def _dead_zone_drive():
    """A drive behind a dead zone of +-0.5 V: a staircase through standstill, the speed
    quantised to 0.01 (an encoder's count), with a little coloured noise while it turns."""
    Ts = 0.01
    levels = [0, 0.3, 1.0, 2.0, 0.4, -1.0, -2.0, 0, 1.5, -0.3, 0.8, 0]
    u = np.repeat(levels, 150).astype(float)
    plant = identune.Model([20.0], [0.2, 1.0], 0.03, deadzone=(-0.5, 0.5))
    y = plant.simulate(u, Ts)
    rng = np.random.default_rng(7)
    noise = np.convolve(rng.normal(0, 0.02, len(u)), np.ones(5) / 5, mode="same")
    y = np.round((y + np.where(np.abs(y) > 0.05, noise, 0.0)) / 0.01) * 0.01
    return identune.Recording(u, y, Ts=Ts, name="deadzone-drive")


@pytest.mark.parametrize("deadzone", ["none", "symmetric"])
def test_model_attributes_are_what_models_json_records_of_them(paper, deadzone):
    """The attributes are the C++ fit results (ident::ModelAssessment), not the parsed
    file; models.json is written from the same results by another path (models_file.cpp),
    so each attribute is checked against its entry."""
    recording = paper if deadzone == "none" else _dead_zone_drive()
    result = identune.fit(recording, structures=["P1D", "P2D"], deadzone=deadzone)
    for m in result.models:
        e = m.entry
        assert m.structure == e["structure"]
        assert m.input == e["input"]
        if deadzone == "symmetric":  # the drive's +-0.5 V, within 1 % (quantised, noisy data)
            assert m.input["deadzone"]["upper"] == pytest.approx(0.5, rel=0.01)
            assert m.input["deadzone"]["lower"] == -m.input["deadzone"]["upper"]
        assert m.parameters == e["parameters"] and m.stddev == e["stddev"]
        for key in ("mse", "aic", "aicc", "bic", "fpe", "residuals"):
            assert getattr(m, key) == e[key], key
        f = e["fit_percent"]
        assert m.fit_percent == (f["validation"] if f["validation"] is not None
                                 else f["estimation"])
        c = e["covariance"]
        if c is None:
            assert m.covariance is None and m.covariance_parameters is None
        else:
            assert m.covariance_parameters == c["parameters"]
            np.testing.assert_array_equal(m.covariance, np.array(c["matrix"], dtype=float))


def test_a_warning_names_the_setting_in_python_and_the_file_and_the_flag_on_the_terminal(
        paper, paper_csv, cli, tmp_path):
    """The library names the field (ProcessFitOptions::max_delay_s); models.json and Python
    name the setting, the CLI's terminal the flag that sets it."""
    result = identune.fit(paper, structures=["P2D"], max_delay_s=0.01)  # the truth: 0.0188 s
    edge = [w for w in result.warnings if "end of the searched range" in w]
    assert len(edge) == 1 and edge[0].endswith("widen the range (max_delay_s)")
    assert result.document["warnings"] == [w for w in result.warnings
                                           if not w.startswith(paper.name)]
    out = tmp_path / "models.json"
    done = cli("fit", paper_csv, "--structures", "P2D", "--max-delay-s", "0.01", "--out", out)
    assert "widen the range (--max-delay-s)" in done.stdout
    assert out.read_text() == result.to_json().replace(paper.name, paper_csv)

#!/usr/bin/env python3
"""The pipeline of Hsieh & Chang (2014), "Modeling and control of a novel ball screw
mechanism", from Python: identify the servo from its recording, compare the first-,
second- and third-order models with the empirical frequency response (the paper's
Fig. 12), tune the refined PID by the genetic algorithm (Table 2's settings, under an
Ms <= 1.4 limit), analyse the loop and export the controller as a C header.

    PYTHONPATH=build/release/python python3 examples/paper_pipeline.py --out paper.png

writes paper.png (the Bode comparison and the closed-loop step response) and paper.h
(the header) and prints a summary. The paper identified
G(s) = 1778/(s^2 + 81.15 s + 1813) e^(-0.0188 s) and preferred it to orders 1 and 3.
"""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import identune  # noqa: E402

SHIPPED = pathlib.Path(__file__).resolve().parent.parent / "datasets" / "paper-servo" / "data.csv"
PAPER = "G(s) = 1778 / (s^2 + 81.15 s + 1813) e^(-0.0188 s)"


def transfer_function(model):
    """num / den e^(-delay s) with 6 significant digits, highest power first."""
    def poly(coefficients):
        n = len(coefficients) - 1
        terms = []
        for k, c in enumerate(coefficients):
            power = n - k
            s = "" if power == 0 else (" s" if power == 1 else f" s^{power}")
            terms.append(f"{c:.6g}{s}" if (c != 1 or power == 0) else s.strip())
        return " + ".join(terms)
    return f"G(s) = {poly(model.num)} / ({poly(model.den)}) e^(-{model.delay_s:.6g} s)"


def bode(ax_mag, ax_phase, result):
    """Each model's exact response against the Welch estimate with its confidence band;
    the estimate's unreliable frequencies (low coherence) are drawn faint."""
    frf = result.empirical_response
    w, reliable = frf["w"], frf["reliable"]
    ax_mag.fill_between(w, frf["magnitude_db_low"], frf["magnitude_db_high"], color="0.85",
                        label="empirical, 95 % band")
    ax_phase.fill_between(w, frf["phase_deg_low"], frf["phase_deg_high"], color="0.85")
    ax_mag.plot(w[reliable], frf["magnitude_db"][reliable], "k.", label="empirical (Welch)")
    ax_mag.plot(w[~reliable], frf["magnitude_db"][~reliable], ".", color="0.6",
                label="empirical, unreliable")
    ax_phase.plot(w[reliable], frf["phase_deg"][reliable], "k.")
    ax_phase.plot(w[~reliable], frf["phase_deg"][~reliable], ".", color="0.6")
    dense = np.logspace(np.log10(w[0]), np.log10(w[-1]), 400)
    for model in result.models:
        g = model.frequency_response(dense)
        style = "-" if model is result.selected else "--"
        ax_mag.semilogx(dense, 20 * np.log10(np.abs(g)), style,
                        label=f"{model.structure} (fit {model.fit_percent:.2f} %)")
        # The deadtime makes the phase fall without bound: unwrapped from w[0] upwards,
        # as the estimate's phase is.
        ax_phase.semilogx(dense, np.degrees(np.unwrap(np.angle(g))), style)
    ax_mag.set_xscale("log")
    ax_phase.set_xscale("log")
    ax_mag.set_ylabel("magnitude [dB]")
    ax_phase.set_ylabel("phase [deg]")
    ax_phase.set_xlabel("frequency [rad/s]")
    ax_mag.set_title("Models against the empirical frequency response (cf. Fig. 12)")
    ax_mag.legend(fontsize=8, loc="lower left")
    for ax in (ax_mag, ax_phase):
        ax.grid(True, which="both", alpha=0.3)


def step(ax_y, ax_u, analysis):
    series = analysis.step_response
    t = series.time_s
    ax_y.plot(t, series.r, "k--", label="reference r")
    ax_y.plot(t, series.y, label="output y")
    ax_y.set_ylabel("y")
    ax_y.set_title(f"Closed-loop step response (Ms {analysis.Ms:.2f})")
    ax_y.legend(fontsize=8)
    ax_u.plot(t, series.u, color="tab:red")
    ax_u.set_ylabel("controller output u")
    ax_u.set_xlabel("time [s]")
    for ax in (ax_y, ax_u):
        ax.grid(True, alpha=0.3)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", type=pathlib.Path, default=SHIPPED,
                        help="the recording (CSV with time,u,y; default: the shipped one)")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("paper_pipeline.png"),
                        help="the figure; the C header is written next to it (.h)")
    args = parser.parse_args()
    header_path = args.out.with_suffix(".h")

    recording = identune.read(args.data)
    result = identune.fit(recording, orders=[1, 2, 3])
    model = result.selected
    tuned = identune.tune(model)  # population 100, 200 generations, Ms <= 1.4
    analysis = identune.analyze(model, tuned)
    header = identune.export_c(tuned)

    fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex="col")
    bode(axes[0, 0], axes[1, 0], result)
    step(axes[0, 1], axes[1, 1], analysis)
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=100)
    header_path.write_text(header)

    g = tuned.gains
    print(f"data: {args.data} ({len(recording.t)} samples, Ts {recording.Ts:g} s)")
    for m in result.models:
        print(f"  {m.structure}: fit {m.fit_percent:.2f} %, BIC {m.bic:.6g}, {transfer_function(m)}")
    print(f"selected: {model.structure}  {transfer_function(model)}")
    print(f"  paper (Eq. 19):  {PAPER}")
    print(f"  why: {result.recommendation}")
    print(f"tuned: Kp {g.Kp:.6g}, Ti {g.Ti:.6g} s, Td {g.Td:.6g} s, b {g.b:.6g}, N {g.N:.6g}; "
          f"ISE {tuned.ise:.6g}, Ms {tuned.Ms:.4g}")
    for warning in tuned.warnings:
        print(f"  warning: {warning}")
    print(f"loop: {'stable' if analysis.stable else 'UNSTABLE'}, Ms {analysis.Ms:.4g}, "
          f"gain margin {analysis.gain_margin:.4g}, phase margin {analysis.phase_margin_deg:.4g} deg, "
          f"delay margin {1e3 * analysis.delay_margin_s:.4g} ms")
    s = analysis.step_response
    print(f"step: overshoot {s.overshoot_percent:.3g} %, rise time {1e3 * s.rise_time_s:.4g} ms, "
          f"settling time {1e3 * s.settling_time_s:.4g} ms")
    print(f"wrote {args.out} and {header_path}")


if __name__ == "__main__":
    main()

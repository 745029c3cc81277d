"""examples/paper_pipeline.py runs as a user runs it and reproduces the paper.

The script runs once (a module fixture, about 2 s) as a child process of this interpreter
(sys.executable, with the inherited PYTHONPATH), in an empty folder and without arguments:
so it must find the shipped recording relative to itself, and write its default outputs,
paper_pipeline.png and paper_pipeline.h, there. The folder of the identune this test
imported goes in front of PYTHONPATH, so that the child imports the same package even
when PYTHONPATH is relative (build/release/python) to a folder the child is not in.
"""
import os
import pathlib
import re
import struct
import subprocess
import sys

import pytest

import identune

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "examples" / "paper_pipeline.py"
DATA = ROOT / "datasets" / "paper-servo" / "data.csv"

# The paper's Eq. (19): G(s) = 1778/(s^2 + 81.15 s + 1813) e^(-0.0188 s).
PAPER_B0, PAPER_A1, PAPER_A0, PAPER_DELAY_S = 1778.0, 81.15, 1813.0, 0.0188


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("paper_pipeline")
    env = dict(os.environ)
    package_parent = str(pathlib.Path(identune.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [package_parent, env.get("PYTHONPATH")]))
    done = subprocess.run([sys.executable, str(SCRIPT)], cwd=folder, env=env,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return folder, done.stdout


def test_figure_is_a_png_of_the_stated_size(run):
    folder, _ = run
    png = (folder / "paper_pipeline.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    # IHDR, the first chunk: width and height, big-endian, at bytes 16-24. The script draws
    # 12 x 7 inches at 100 dpi.
    assert png[12:16] == b"IHDR"
    assert struct.unpack(">II", png[16:24]) == (1200, 700)
    # Four panels of curves and markers; an empty 1200 x 700 canvas compresses to a few kB.
    assert len(png) > 30_000


def test_header_holds_the_gain_that_tune_gives(run):
    folder, _ = run
    header = (folder / "paper_pipeline.h").read_text()
    expected = identune.tune(identune.fit(identune.read(DATA), orders=[1, 2, 3]).selected).gains.Kp
    # The coefficient as the controller uses it: a float literal, rounded to float's 24
    # bits (relative 6e-8) and printed in 7 digits or more, so within 1e-6 relative.
    coefficient = re.search(r"^\s*([-+0-9.eE]+)f, /\* Kp \*/", header, re.MULTILINE)
    assert coefficient, header
    assert float(coefficient.group(1)) == pytest.approx(expected, rel=1e-6)
    # The provenance comment's continuous gain, in 6 significant digits.
    comment = re.search(r"continuous gains Kp ([-+0-9.eE]+),", header)
    assert comment, header
    assert float(comment.group(1)) == pytest.approx(expected, rel=1e-5)


def test_summary_selects_the_papers_model(run):
    _, out = run
    line = re.search(r"^selected: (\w+)\s+G\(s\) = (\S+) / \(s\^2 \+ (\S+) s \+ (\S+)\) "
                     r"e\^\(-(\S+) s\)$", out, re.MULTILINE)
    assert line, out
    structure, b0, a1, a0, delay_s = line.groups()
    assert structure == "P2D"
    # K and the denominator within 1 %, the deadtime within 0.5 ms of the paper's.
    assert float(b0) == pytest.approx(PAPER_B0, rel=0.01)
    assert float(a1) == pytest.approx(PAPER_A1, rel=0.01)
    assert float(a0) == pytest.approx(PAPER_A0, rel=0.01)
    assert float(delay_s) == pytest.approx(PAPER_DELAY_S, abs=0.5e-3)
    # Every order of the paper's comparison was fitted and printed.
    assert re.findall(r"^  (P\dD): fit", out, re.MULTILINE) == ["P1D", "P2D", "P3D"]

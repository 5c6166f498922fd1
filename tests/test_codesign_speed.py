"""The co-design sample rate and benchmarks: the standard trajectories keep their segment
boundaries on the grid at every rate of the convergence table, the table of
docs/codesign.md is current, and the co-design benchmark runs."""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from stewart_pin.params import DOF_NAMES, load_params
from stewart_pin.trajectory import standard_trajectories
from stewart_pin.trajectory.standard import rest_to_rest_profile

ROOT = Path(__file__).resolve().parents[1]


def _bench(name: str):
    sys.path.insert(0, str(ROOT / "benchmarks"))  # bench_codesign imports its sibling
    try:
        spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    return module


@pytest.mark.parametrize("rate", [100.0, 200.0, 500.0, 1000.0])
def test_segment_boundaries_are_samples_at_every_table_rate(rate):
    params = load_params("fum")
    for dof, tr in standard_trajectories(params, sample_rate=rate).items():
        lim = params.workspace.limits(dof)
        Ts = rest_to_rest_profile(lim.range, lim.max_velocity, lim.max_acceleration).duration
        m = math.ceil(Ts * rate)
        assert tr.n_samples == 4 * m + 1, dof
        k = np.arange(5) * m
        np.testing.assert_allclose(tr.times[k], np.arange(5) * Ts, rtol=0, atol=1e-12)
        assert np.all(np.diff(tr.times) <= 1.0 / rate + 1e-12)
        # at each boundary the DoF is at 0, +range, 0, -range, 0 and at rest (the MRP
        # moves the platform origin only through rotations: compare the angle or, for a
        # translation, the platform origin itself, R = I)
        i = DOF_NAMES.index(dof)
        np.testing.assert_allclose(tr.X[k, i], [0, lim.range, 0, -lim.range, 0], atol=1e-12)
        np.testing.assert_allclose(tr.Xdot[k], 0.0, atol=1e-12)


def test_docs_sample_rate_table_is_current():
    text = (ROOT / "docs" / "codesign.md").read_text()
    begin, end = "<!-- sample-rate:begin -->\n", "\n<!-- sample-rate:end -->"
    assert text.split(begin, 1)[1].split(end, 1)[0] == _bench("sample_rate_convergence").table()


def test_codesign_benchmark_runs(capsys):
    bench = _bench("bench_codesign")
    assert bench.main(["--rate", "20", "--candidates", "3", "--repeat", "1", "--loop-samples", "4", "--whole", "2"]) == 0
    out = capsys.readouterr().out
    for route in ("batch", "fused", "numpy", "loop"):
        assert f"\n{route} " in out
    diff = float(out.split("batch vs numpy ")[1].split(",")[0])
    assert diff < 1e-12
    # the whole candidate with every constraint, its parts and the ratio to the kernel-only one
    assert "natural_frequency" in out and "load average" in out
    for part in ("whole ", "feasibility constraints, compiled pass", "natural frequency screen", "drive figures"):
        assert f"\n{part}" in out or f"\n  {part}" in out, part
    assert float(out.split("whole candidate ")[-1].split(" ms = ")[1].split(" x")[0]) > 1.0
    # alternated with the kernel in the evaluator's chunks: the ratio and the goal's
    pair = out.split("\nalternated, ")[1]
    assert float(pair.split("ratio ")[1].split(" x")[0]) > 1.0
    kernel_ms = float(pair.split("chunks ")[1].split(" ms")[0])
    samples_per_s = float(pair.split(" ms (")[1].split(" samples/s")[0].replace(",", ""))
    goal = float(pair.split(" M samples/s), is ")[1].split(" x")[0])  # 3 ms at 1.66 M samples/s
    assert goal == pytest.approx(3.0 / (kernel_ms * samples_per_s / 1.66e6), rel=2e-2)

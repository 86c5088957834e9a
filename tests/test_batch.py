"""The batch engine: results independent of threads and batch company, divergent runs reported and
isolated, and the measurement noise (counter-based, so deterministic per run)."""

import dataclasses
import re
import subprocess
import sys
from pathlib import Path

import numba
import numpy as np
import pytest
from scipy import stats

from quadtrack.config import build_spec
from quadtrack.control import cascade
from quadtrack.control.cascade_slots import G_C1, G_C3, G_C4, G_DMINUS, G_DPLUS, G_LOBS, G_R0, N_GAIN
from quadtrack.core import layout as L
from quadtrack.core.counter_rng import normal_quad, philox, polar
from quadtrack.simulation.metrics import run_metrics
from quadtrack.simulation.run import SimSettings, simulate_batch
from quadtrack.studies.paper import scenario_config

SHORT = SimSettings(duration=2.0)
SIGMA = np.repeat([1e-3, 1e-3, 1e-2, 1e-2], 3)  # position, attitude, velocity, rates


def _with(spec, **changes):
    """``spec`` with single array slots changed: name=(index, value)."""
    arrays = {}
    for name, (index, value) in changes.items():
        a = getattr(spec, name).copy()
        a[index] = value
        arrays[name] = a
    return dataclasses.replace(spec, **arrays)


def _gain(c, slot) -> int:
    """The position of channel c's gain ``slot`` in the cascade's parameter row."""
    return cascade.CP_GAINS + c * N_GAIN + slot


@pytest.fixture(scope="module")
def specs():
    ppstsmc = build_spec(scenario_config("disturbed"))
    seed_funnel = build_spec(scenario_config("disturbed", "ppstsmc-robust"))
    # the paper-tuned PID: from 900 rad/s of roll its loop passes the rate limit (the robust one's does not)
    pid = build_spec(scenario_config("disturbed", "pid-papertuned"))
    return {
        "ppstsmc": ppstsmc,
        "pid": pid,
        "noisy": dataclasses.replace(ppstsmc, noise=SIGMA, seed=12345),
        "fast_start": _with(seed_funnel, x0=(L.VX, 5.0)),  # runs out of its x funnel
        "observer_unstable": _with(ppstsmc, params=(_gain(3, G_LOBS), 3000.0)),  # L dt = 3: Euler blows up
        "negative_gain": _with(pid, params=(_gain(3, G_R0), -50.0)),  # a roll loop that pushes away
        "spinning": _with(pid, x0=(L.DPHI, 900.0)),  # starts just below the rate sanity limit
    }


def _status(result, i):
    return result.status_name(i)


def test_divergent_runs_are_reported_and_the_others_unchanged(specs):
    names = list(specs)
    batch = simulate_batch(list(specs.values()), SHORT)
    expected = {
        "ppstsmc": "ok",
        "pid": "ok",
        "noisy": "ok",
        "fast_start": "funnel_exit",
        "observer_unstable": "state_limit",
        "negative_gain": "state_limit",
        "spinning": "state_limit",
    }
    assert {n: _status(batch, i) for i, n in enumerate(names)} == expected
    for i, n in enumerate(names):
        m = run_metrics(batch.metrics[i], int(batch.status[i]), SHORT.dt)
        if expected[n] == "ok":
            assert m["valid_until"] == pytest.approx(2.0) and m["status_time"] is None
        else:
            assert m["diverged"] and 0.0 <= m["status_time"] < 1.0
        alone = simulate_batch([specs[n]], SHORT)  # the same run with no company
        np.testing.assert_array_equal(alone.metrics[0], batch.metrics[i], err_msg=n)
        assert alone.status[0] == batch.status[i]


def test_results_do_not_depend_on_the_thread_count(specs):
    runs = list(specs.values()) * 2
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("one numba thread only: nothing to compare against")
    counts = (1, 2)
    results = []
    for n in counts:
        numba.set_num_threads(n)
        try:
            results.append(simulate_batch(runs, SHORT))
        finally:
            numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    for r in results[1:]:
        np.testing.assert_array_equal(r.metrics, results[0].metrics)
        np.testing.assert_array_equal(r.status, results[0].status)


def test_measurement_noise_is_a_function_of_the_run_seed(specs):
    noisy = specs["noisy"]
    other_seed = dataclasses.replace(noisy, seed=noisy.seed + 1)
    r = simulate_batch([specs["ppstsmc"], noisy, other_seed, noisy], SHORT, record=(0, 1))
    np.testing.assert_array_equal(r.metrics[1], r.metrics[3])  # same seed, other batch slot
    assert not np.array_equal(r.metrics[1], r.metrics[2], equal_nan=True)
    assert not np.array_equal(r.metrics[0], r.metrics[1], equal_nan=True)
    # the noise reaches the controller, not the plant's truth: small, but the flight differs
    clean, measured = r.series(0), r.series(1)
    gap = np.max(np.abs(clean["x"] - measured["x"]))
    assert 1e-6 < gap < 5e-2  # a few cm: the noise moves the steps at which the start clips the rotors
    zero = dataclasses.replace(specs["ppstsmc"], noise=np.zeros(L.N_NOISE), seed=99)
    np.testing.assert_array_equal(simulate_batch([zero], SHORT).metrics[0], r.metrics[0])


def test_philox_matches_the_random123_known_answers():
    u = np.uint64
    cases = [
        ((0, 0, 0, 0), (0, 0), (0x6627E8D5, 0xE169C58D, 0xBC57AC4C, 0x9B00DBD8)),
        ((0xFFFFFFFF,) * 4, (0xFFFFFFFF,) * 2, (0x408F276D, 0x41C83B0E, 0xA20BC7C6, 0x6D5451FD)),
        (
            (0x243F6A88, 0x85A308D3, 0x13198A2E, 0x03707344),
            (0xA4093822, 0x299F31D0),
            (0xD16CFE09, 0x94FDCCEB, 0x5001E420, 0x24126EA1),
        ),
    ]
    for counter, key, expected in cases:
        assert tuple(int(w) for w in philox(*map(u, counter), *map(u, key))) == expected


def test_noise_draws_are_standard_normal_and_independent():
    quads = np.array([normal_quad(7, k, q) for k in range(3000) for q in range(2)])
    draws = quads.ravel()
    n = draws.size  # 24,000 draws
    assert abs(draws.mean()) < 4 / np.sqrt(n)  # 4 standard errors
    assert abs(draws.std() - 1.0) < 4 * np.sqrt(0.5 / n)
    assert abs(np.mean(draws**4) - 3.0) < 4 * np.sqrt(96 / n)  # Gaussian kurtosis; Var z^4 = 105 - 9
    assert stats.kstest(draws, "norm").pvalue > 0.01
    assert abs(np.corrcoef(draws[:-1], draws[1:])[0, 1]) < 4 / np.sqrt(n)
    # the four draws of one Philox call: uncorrelated, also in their squares (the two of a Box-Muller pair
    # share a radius, which would show there if the pair were not independent)
    m = quads.shape[0]
    for i in range(4):
        for j in range(i):
            assert abs(np.corrcoef(quads[:, i], quads[:, j])[0, 1]) < 4 / np.sqrt(m)
            assert abs(np.corrcoef(quads[:, i] ** 2, quads[:, j] ** 2)[0, 1]) < 4 / np.sqrt(m)
    other = np.array([normal_quad(8, k, 0) for k in range(1500)]).ravel()  # another seed, same counters
    assert abs(np.corrcoef(draws[: other.size], other)[0, 1]) < 4 / np.sqrt(other.size)
    wind = np.array([normal_quad(7, k, 0, 1) for k in range(1500)]).ravel()  # another stream, same counters
    assert abs(np.corrcoef(draws[: wind.size], wind)[0, 1]) < 4 / np.sqrt(wind.size)


def test_box_muller_s_table_angle_is_the_sine_and_cosine():
    """The angle 2 pi u of a word's uniform u = (w + 1/2) 2^-32, from a table angle and a remainder, equals
    the direct Box-Muller pair to round-off, at the table's edges too (the direct formula's argument 2 pi u is
    itself rounded, by up to 2 pi 2^-53 = 7e-16)."""
    import math

    rng = np.random.default_rng(5)
    edges = [0, 1, 2**24 - 1, 2**24, 2**31, 2**32 - 2**24, 2**32 - 1]
    for radius_word, angle_word in zip(rng.integers(0, 2**32, 40), [*edges, *rng.integers(0, 2**32, 33)]):
        radius = math.sqrt(-2.0 * math.log((radius_word + 0.5) / 2**32))
        angle = 2.0 * math.pi * (angle_word + 0.5) / 2**32
        n0, n1 = polar(np.uint64(radius_word), np.uint64(angle_word))
        assert n0 == pytest.approx(radius * math.cos(angle), rel=0, abs=1e-15 * radius)
        assert n1 == pytest.approx(radius * math.sin(angle), rel=0, abs=1e-15 * radius)


def test_the_kernels_shortcuts_equal_the_direct_formulas():
    """The step avoids transcendental functions where algebra gives the same number to round-off."""
    import math

    from quadtrack.control import funnel, surfaces
    from quadtrack.core.angle_sum import add_angle
    from quadtrack.model.dynamics import derivative
    from quadtrack.scenario.disturbances import channel_disturbance, disturbance, sources
    from quadtrack.scenario.references import paper

    g = cascade.gain_rows(build_spec(scenario_config("normal")).params)[0].copy()
    g[G_DPLUS], g[G_DMINUS] = 0.8, 1.3
    for alpha in (-0.79, -0.3, -1e-9, 0.0, 0.25, 0.25 + 1e-12, 0.4, 1.29):  # 0.25: the centre, lam = 0
        lam, *_, m = funnel.funnel_error_at(alpha * 0.5, 0.1, 0.0, (0.5, -0.2, 0.1), g)
        assert m == pytest.approx(math.expm1(-2 * abs(lam)), rel=1e-12, abs=1e-15)
    lin = g.copy()
    lin[G_C1], lin[G_C4] = 0.0, 0.0
    assert surfaces.surface(0.3, -0.2, lin) == (-0.2 + lin[G_C3] * 0.3, lin[G_C3])
    for angle in (0.3, -2.0, 3.1):
        for delta in (1e-4, -0.02, 0.029, 0.5, -1.0):
            c, s = add_angle(math.cos(angle), math.sin(angle), delta)
            assert abs(c - math.cos(angle + delta)) < 4e-16 and abs(s - math.sin(angle + delta)) < 4e-16
    dist = build_spec(scenario_config("disturbed")).dist.copy()
    dist[4, 0] = 0.3  # one channel differs from the others
    src = sources(dist)
    assert list(src) == [0, 0, 0, 0, 4, 0]
    out = np.zeros(6)
    disturbance(0, 2.7, dist, src, out)
    np.testing.assert_array_equal(out, [channel_disturbance(0, 2.7, dist[i]) for i in range(6)])
    r = np.zeros((4, 3))
    paper(7.3, np.zeros(L.N_REF), r)
    w = math.pi / 5
    np.testing.assert_allclose(
        r[0], [math.sin(w * 7.3), w * math.cos(w * 7.3), -w * w * math.sin(w * 7.3)], rtol=0, atol=1e-15
    )
    spec = build_spec(scenario_config("disturbed"))
    x = np.array([0.1, -0.2, 0.3, 0.2, -0.1, 0.4, 1.0, -1.0, 0.5, 2.0, -3.0, 1.5])
    u, d, xdot = np.array([21.0, 0.01, -0.02, 0.003]), np.full(6, 0.1), np.zeros(12)
    derivative(x, u, d, spec.plant, xdot)
    m_, grav, ix, iy, iz = (spec.plant[i] for i in (L.P_MASS, L.P_GRAV, L.P_IX, L.P_IY, L.P_IZ))
    rz = math.cos(0.2) * math.cos(-0.1)
    assert xdot[L.VZ] == pytest.approx(u[0] / m_ * rz - grav + 0.1, rel=1e-14)
    assert xdot[L.DPHI] == pytest.approx((u[1] + (iy - iz) * x[10] * x[11]) / ix + 0.1, rel=1e-13)


def test_max_rise_is_unknown_when_a_channel_never_rises():
    from quadtrack.core.layout import CHANNELS, M_E0, M_N_SAMPLES, M_T10, M_T90, M_T_END, N_METRIC
    from quadtrack.simulation.monitor import init_metrics as _init_metrics

    m = np.zeros(N_METRIC)
    _init_metrics(m)
    m[M_N_SAMPLES], m[M_T_END] = 1000.0, 1.0
    for name, t10, t90 in (("x", 0.1, 0.5), ("y", 0.1, 0.3), ("z", 0.2, 0.9)):
        c = CHANNELS.index(name)
        m[M_E0 + c], m[M_T10 + c], m[M_T90 + c] = 0.2, t10, t90
    m[M_E0 + CHANNELS.index("psi")] = 0.2  # off its reference, never within 10 %
    rise = run_metrics(m, 0, 0.001)["rise_time"]
    assert rise["min"] == pytest.approx(0.2) and rise["max"] is None and rise["never"] == ["psi"]
    m[M_E0 + CHANNELS.index("psi")] = 0.0  # starting on the reference is not a failure to rise
    rise = run_metrics(m, 0, 0.001)["rise_time"]
    assert rise["max"] == pytest.approx(0.7) and rise["never"] == []


def test_the_peer_benchmark_prints_a_line_per_fleet_with_or_without_crazyflow():
    """benchmarks/peers.py at a tiny size: quadtrack's two rates per fleet, then crazyflow's and the ratios, or
    one clause saying crazyflow is not installed for that Python (quadtrack does not depend on it)."""
    script = Path(__file__).resolve().parents[1] / "benchmarks" / "peers.py"
    argv = [sys.executable, str(script), "--vehicles", "2", "--seconds", "0.01", "--repeat", "1"]
    out = subprocess.run(argv, capture_output=True, text=True, check=True, timeout=600).stdout.splitlines()
    assert out[0].startswith("vehicle-steps/s (M)") and len(out) == 2
    ours = r"2 vehicles: quadtrack pid [\d.]+, quadtrack ppstsmc [\d.]+"
    assert re.fullmatch(ours + r"(; crazyflow is not installed for .*: no comparison|, crazyflow euler .*x)", out[1])


def test_a_kernel_closes_over_the_digest_alone():
    """numba hashes a cached function's closure into its cache key: every kernel's one cell is the sources'
    digest, a string the same in every process (a compiled function there would miss the cache each time)."""
    from quadtrack.core.jit import core_digest
    from quadtrack.simulation.kernel import KERNELS, UNKNOWN

    for runs in (*KERNELS.values(), UNKNOWN):
        function = getattr(runs, "py_func", runs)
        assert [c.cell_contents for c in function.__closure__] == [core_digest()]

"""Describing-function analysis of a configured controller's attitude channels, and its validation against
the simulator (docs/results/describing.md).

``analyze`` gives, per attitude channel of the inner loop, the harmonic balance's limit cycles
(control/describing.py) under the vehicle's rotor lag and delay, and the critical lag and delay. ``validate``
flies a sweep of rotor lag x measurement delay on the realistic paper vehicle (a hover from a small attitude
offset, no noise, wind or disturbance, so that a limit cycle is measurable) and sets the measured amplitude
and frequency of s and of the attitude error beside the predicted ones.
"""

import math
from dataclasses import dataclass

import numpy as np

from ..config import Config, build_spec
from ..config.feasibility import channel, start_amplitude
from ..control.describing import Channel, LimitCycle, Prediction, critical, predict
from ..core import layout as L
from ..simulation.metrics import run_metrics
from ..simulation.run import simulate_batch

ATTITUDE = ("phi", "theta", "psi")
"""The inner loop's channels, index 3 + j."""
LAG_RANGE = 0.1
"""The largest rotor lag (s) the critical lag is looked for below."""
DELAY_RANGE = 50
"""The largest measurement delay (control periods) the critical delay is looked for below."""


@dataclass(frozen=True)
class ChannelAnalysis:
    """One attitude channel's analysis: its ``channel`` (eq. L), the ``prediction`` from its start,
    the critical rotor lag (s) and the critical measurement delay (control periods, fractional) at which it
    diverges or its oscillation leaves the monitored band (nan: already at 0; inf: not in the range)."""

    name: str
    channel: Channel
    prediction: Prediction
    critical_lag: float
    critical_delay: float


def analyze_channel(spec, dt: float, index: int, name: str) -> ChannelAnalysis:
    """``ChannelAnalysis`` of channel ``index`` (3, 4, 5) of a run's ``spec`` (config.build_spec) at period dt."""
    ch, a0 = channel(spec, dt, index), start_amplitude(spec, index)
    hold = 0.5 * dt
    lag = critical(ch, "tau", 0.0, LAG_RANGE, a0)
    delay = critical(ch, "delay", hold, hold + DELAY_RANGE * dt, a0)
    return ChannelAnalysis(name, ch, predict(ch, a0), lag, (delay - hold) / dt)


def analyze(config: Config, channels=ATTITUDE) -> list:
    """The describing-function analysis of a configured run's inner loop, one ``ChannelAnalysis`` per name
    of ``channels`` (of ``ATTITUDE``).

    Parameters
    ----------
    config : Config
        The run: its controller (the cascade), and its plant's rotor lag, delay and rotor limits.
    channels : sequence of str
        Which attitude channels.

    Returns
    -------
    list of ChannelAnalysis
        In the order of ``channels``.
    """
    unknown = [c for c in channels if c not in ATTITUDE]
    if unknown:
        raise ValueError(f"channel {unknown[0]!r} is not an attitude channel; choose from {', '.join(ATTITUDE)}")
    spec, dt = build_spec(config), config.simulation.dt
    return [analyze_channel(spec, dt, 3 + ATTITUDE.index(c), c) for c in channels]


def _cycle_text(c: LimitCycle) -> str:
    kind = "attracting" if c.attracting else "repelling"
    return f"{kind} a = {c.a:.4g}, {c.w / (2 * math.pi):.4g} Hz, e = {c.e:.3g}"


def _ms(x: float, unit: float, suffix: str) -> str:
    if math.isnan(x):
        return "already at 0"
    return f"> {LAG_RANGE * 1e3:g} ms" if math.isinf(x) and suffix == " ms" else f"{x * unit:.3g}{suffix}"


def markdown(config: Config, found: list) -> str:
    """The analysis as a Markdown table: per channel its law, the predicted limit cycles, the outcome from
    the configured start against the monitored band, and the critical lag and delay."""
    plant = build_spec(config).plant
    head = (
        f"Controller `{config.controller.name}`, rotor lag {plant[L.P_TAU_M] * 1e3:g} ms, measurement delay "
        f"{plant[L.P_DELAY]:g} periods of {config.simulation.dt * 1e3:g} ms.\n\n"
        "| channel | law | limit cycles (s amplitude, frequency, error amplitude) | from the start | band "
        "| critical lag (at this delay) | critical delay (at this lag) |\n|---|---|---|---|---:|---:|---:|"
    )
    rows = []
    for f in found:
        p = f.prediction
        cycles = "; ".join(_cycle_text(c) for c in p.cycles) or "none"
        outcome = "diverges" if not p.stable else "rest" if p.cycle is None else f"cycle, e = {p.cycle.e:.3g}"
        delay = "already at 0" if math.isnan(f.critical_delay) else f"{f.critical_delay:.3g} periods"
        if math.isinf(f.critical_delay):
            delay = f"> {DELAY_RANGE} periods"
        rows.append(
            f"| {f.name} | `{f.channel.law}` | {cycles} | {outcome} | {f.channel.rho_inf:.3g} "
            f"| {_ms(f.critical_lag, 1e3, ' ms')} | {delay} |"
        )
    return head + "\n" + "\n".join(rows) + "\n"


SWEEP_LAGS = (0.0, 0.002, 0.005, 0.010, 0.015, 0.020, 0.030)
"""Rotor lags tau_m (s) of the validation sweep."""
SWEEP_DELAYS = (0, 2, 5, 10)
"""Measurement delays (control periods of 1 ms) of the validation sweep."""
SWEEP_DURATION = 4.0
"""Seconds flown per cell; the last half is measured."""
SWEEP_START = (0.05, -0.03, 0.02)
"""The start's attitude offset (rad): the hover is otherwise at rest on its reference."""


def sweep_config(controller: str, tau: float, delay: int, duration: float = SWEEP_DURATION) -> Config:
    """A hover of the realistic paper vehicle (its rotor limits and aerodynamics; no noise, wind or
    disturbance) with rotor lag tau (s) and a measurement delay of ``delay`` control periods, flown by the
    preset ``controller`` from the attitude offset ``SWEEP_START``."""
    plant = {"kind": "rigid_body", "vehicle": "paper", "rotors": {"tau_m": tau}, "sensors": {"delay": delay}}
    return Config.model_validate(
        {
            "plant": plant,
            "controller": {"name": controller},
            "reference": {"kind": "hover"},
            "disturbance": {"kind": "none"},
            "initial": {"position": [0.0, 0.0, 0.0], "attitude": list(SWEEP_START)},
            "simulation": {"duration": duration},
        }
    )


def _late(t, x):
    """The last half of a recorded signal, or None when it is too short or not finite."""
    t, x = np.asarray(t), np.asarray(x)
    k = t >= t[-1] / 2
    if k.sum() < 16 or not np.all(np.isfinite(x[k])):
        return None
    return t[k], x[k]


def harmonic(t, x, w: float) -> float:
    """The amplitude of the first harmonic at w (rad/s) of a signal over the last half of a run: twice the
    modulus of its Hann-windowed Fourier sum at w, over the window's sum (nan when not measurable)."""
    late = _late(t, x)
    if late is None or not math.isfinite(w):
        return math.nan
    t, x = late
    win = np.hanning(len(x))
    return float(2.0 * abs(np.sum((x - x.mean()) * win * np.exp(-1j * w * t))) / win.sum())


def measured_cycle(t, x) -> tuple:
    """(first-harmonic amplitude, FFT peak frequency in rad/s, half the peak to peak) of a signal over the
    last half of a run: the peak of its Hann-windowed spectrum (mean removed), interpolated by a parabola
    in the log spectrum, and ``harmonic`` there. nan for a run too short or not finite."""
    late = _late(t, x)
    if late is None:
        return math.nan, math.nan, math.nan
    t, x = late
    spec = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(len(x))))
    i = 1 + int(np.argmax(spec[1:]))
    peak = float(i)
    if 1 < i < len(spec) - 1:
        y0, y1, y2 = np.log(spec[i - 1 : i + 2] + 1e-300)
        peak = i + 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)
    w = 2 * math.pi * peak / (len(x) * (t[1] - t[0]))
    return harmonic(t, x, w), w, float(np.ptp(x) / 2)


def _predicted(spec, dt: float, index: int) -> dict:
    """The prediction's columns of one channel of a sweep cell."""
    ch = channel(spec, dt, index)
    pred = predict(ch, start_amplitude(spec, index))
    cyc = pred.cycle
    return {
        "stable": pred.stable,
        "keeps": pred.keeps(ch.rho_inf),
        "a": cyc.a if cyc else 0.0,
        "w": cyc.w if cyc else math.nan,
        "e": cyc.e if cyc else 0.0,
        "band": ch.rho_inf,
    }


def validate(controllers, lags=SWEEP_LAGS, delays=SWEEP_DELAYS, duration: float = SWEEP_DURATION, channels=("phi",)):
    """The sweep lag x delay x controller flown as one batch (``sweep_config``) and set beside the prediction.

    Parameters
    ----------
    controllers : sequence of str
        Presets (cascade controllers).
    lags : sequence of float
        Rotor lags (s).
    delays : sequence of int
        Measurement delays (control periods).
    duration : float
        Seconds flown per cell.
    channels : sequence of str
        Attitude channels measured and predicted.

    Returns
    -------
    list of dict
        One per cell: ``controller``, ``tau_m``, ``delay``, ``status``, ``success``, and per channel c its
        ``measured`` (amplitude and FFT peak of s_c and of e_c) and ``predicted`` (``_predicted``) columns.
    """
    cells = [(c, tau, d) for c in controllers for tau in lags for d in delays]
    configs = [sweep_config(c, tau, d, duration) for c, tau, d in cells]
    specs = [build_spec(c) for c in configs]
    result = simulate_batch(specs, configs[0].simulation.settings(), record=range(len(cells)))
    rows = []
    for i, ((name, tau, d), config, spec) in enumerate(zip(cells, configs, specs)):
        metrics = run_metrics(result.metrics[i], int(result.status[i]), result.settings.dt)
        series = result.series(i)
        row = {"controller": name, "tau_m": tau, "delay": d, "status": metrics["status"]}
        row["success"] = bool(metrics["success"])
        for c in channels:
            a_s, w_s, half = measured_cycle(series["t"], series[f"s_{c}"])
            a_e, w_e, half_e = measured_cycle(series["t"], series[f"e_{c}"])
            row[c] = {
                "measured": {
                    "a": a_s,
                    "w": w_s,
                    "half_ptp": half,
                    "e": harmonic(series["t"], series[f"e_{c}"], w_s),
                    "e_peak": a_e,
                    "w_e": w_e,
                    "e_half_ptp": half_e,
                },
                "predicted": _predicted(spec, config.simulation.dt, 3 + ATTITUDE.index(c)),
            }
        rows.append(row)
    return rows

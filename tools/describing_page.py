"""Regenerate docs/results/describing.md and docs/img/describing.png: the describing-function prediction
(quadtrack.studies.describing) against the simulator over rotor lag x measurement delay, for every compared
controller.

    NUMBA_NUM_THREADS=1 python tools/describing_page.py            # writes the page, the figure and the JSON
    NUMBA_NUM_THREADS=1 python tools/describing_page.py --check    # prints the summary only

Each cell is a hover of the realistic paper vehicle (15 N rotors, aerodynamics; no noise, wind or
disturbance) from a roll of 0.05 rad, pitch -0.03 rad and yaw 0.02 rad, 4 s; the last 2 s are measured.
"""

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from quadtrack.config import build_spec
from quadtrack.config.feasibility import channel, start_amplitude
from quadtrack.control.controllers import CONTROLLERS
from quadtrack.control.describing import critical
from quadtrack.studies import describing as S

ROOT = Path(__file__).resolve().parents[1]
PAGE, FIGURE, DATA = (
    ROOT / "docs/results/describing.md",
    ROOT / "docs/img/describing.png",
    ROOT / "docs/results/describing.json",
)
COMPARED = [n for n, r in CONTROLLERS.items() if r.compared]
REST = 1e-3
"""A measured s amplitude below this (with no divergence) is rest, not a limit cycle."""
COMMAND = "python tools/describing_page.py"


def measured_kind(row) -> str:
    if row["status"] != "ok":
        return "diverged"
    return "rest" if row["phi"]["measured"]["a"] < REST else "cycle"


def predicted_kind(row) -> str:
    p = row["phi"]["predicted"]
    return "diverges" if not p["stable"] else "rest" if p["a"] == 0.0 else "cycle"


def predicted_critical_lag(name: str, delay: int) -> float:
    """The smallest lag at which any attitude channel diverges or leaves its band (s)."""
    spec = build_spec(S.sweep_config(name, 0.0, delay))
    found = [critical(channel(spec, 0.001, i), "tau", 0.0, 0.1, start_amplitude(spec, i)) for i in (3, 5)]
    return min(0.0 if math.isnan(x) else x for x in found)


def grid_index(lag: float) -> int:
    """The first grid lag at or above ``lag`` (len(grid): beyond it)."""
    return next((i for i, t in enumerate(S.SWEEP_LAGS) if t >= lag - 1e-12), len(S.SWEEP_LAGS))


def measured_critical(rows, name: str, delay: int) -> int:
    cells = sorted((r for r in rows if r["controller"] == name and r["delay"] == delay), key=lambda r: r["tau_m"])
    return next((i for i, r in enumerate(cells) if not r["success"]), len(cells))


def summarise(rows, critical_rows=None) -> dict:
    """Per controller: the kinds' agreement, the cycles within the targets (the first-harmonic amplitude of
    s and half its peak to peak), the critical lags (``critical_rows``: reuse those of an earlier summary)."""
    out = {}
    for name in COMPARED:
        mine = [r for r in rows if r["controller"] == name]
        both = [r for r in mine if measured_kind(r) == "cycle" and predicted_kind(r) == "cycle"]
        ratio_a = [r["phi"]["predicted"]["a"] / r["phi"]["measured"]["a"] for r in both]
        ratio_h = [r["phi"]["predicted"]["a"] / r["phi"]["measured"]["half_ptp"] for r in both]
        ratio_w = [r["phi"]["predicted"]["w"] / r["phi"]["measured"]["w"] for r in both]
        crit = critical_rows[name]["critical"] if critical_rows else []
        for d in [] if critical_rows else S.SWEEP_DELAYS:
            lag = predicted_critical_lag(name, d)
            crit.append(
                {"delay": d, "measured": measured_critical(rows, name, d), "predicted": grid_index(lag), "lag": lag}
            )
        out[name] = {
            "cells": len(mine),
            "measured_cycles": sum(measured_kind(r) == "cycle" for r in mine),
            "kind_agrees": sum(
                measured_kind(r) == predicted_kind(r)
                or (measured_kind(r), predicted_kind(r)) == ("diverged", "diverges")
                for r in mine
            ),
            "both_cycles": len(both),
            "amplitude_ok": sum(1 / 1.5 <= x <= 1.5 for x in ratio_a),
            "half_ptp_ok": sum(1 / 1.5 <= x <= 1.5 for x in ratio_h),
            "amplitude_ratio_median": float(np.median(ratio_a)) if ratio_a else math.nan,
            "frequency_ok": sum(abs(x - 1) <= 0.25 for x in ratio_w),
            "critical": crit,
        }
    return out


def _lag_text(i: int) -> str:
    return f"{S.SWEEP_LAGS[i] * 1e3:g}" if i < len(S.SWEEP_LAGS) else f"> {S.SWEEP_LAGS[-1] * 1e3:g}"


def _cell(r) -> str:
    m, p = r["phi"]["measured"], r["phi"]["predicted"]
    meas = {"diverged": "div", "rest": "rest", "cycle": f"{m['a']:.2g} / {m['w'] / (2 * math.pi):.3g}"}[
        measured_kind(r)
    ]
    pred = {"diverges": "div", "rest": "rest", "cycle": f"{p['a']:.2g} / {p['w'] / (2 * math.pi):.3g}"}[
        predicted_kind(r)
    ]
    return ("S " if r["success"] else "") + f"{meas} : {pred}"


def grid_table(rows, name: str) -> list:
    out = [f"### `{name}`", "", "| tau_m (ms) | " + " | ".join(f"delay {d}" for d in S.SWEEP_DELAYS) + " |"]
    out.append("|---:|" + "---|" * len(S.SWEEP_DELAYS))
    for tau in S.SWEEP_LAGS:
        cells = [r for r in rows if r["controller"] == name and r["tau_m"] == tau]
        cells = sorted(cells, key=lambda r: r["delay"])
        out.append(f"| {tau * 1e3:g} | " + " | ".join(_cell(r) for r in cells) + " |")
    return out + [""]


def summary_table(summary) -> list:
    out = [
        "| controller | cells with a cycle, measured | kind agrees | cycles in both | amplitude within 1.5x "
        "(first harmonic; half peak to peak) | median predicted / measured amplitude | frequency within 25 % "
        "| critical lag per delay 0, 2, 5, 10: measured / predicted (ms) | within one step |",
        "|---|---:|---:|---:|---:|---:|---:|---|---:|",
    ]
    for name, s in summary.items():
        crit = ", ".join(f"{_lag_text(c['measured'])} / {_lag_text(c['predicted'])}" for c in s["critical"])
        close = sum(abs(c["measured"] - c["predicted"]) <= 1 for c in s["critical"])
        n = s["both_cycles"]
        out.append(
            f"| `{name}` | {s['measured_cycles']}/{s['cells']} | {s['kind_agrees']}/{s['cells']} | {n} "
            f"| {s['amplitude_ok']}/{n}; {s['half_ptp_ok']}/{n} | {s['amplitude_ratio_median']:.2f} "
            f"| {s['frequency_ok']}/{n} | {crit} | {close}/{len(s['critical'])} |"
        )
    return out + [""]


def figure(rows, summary, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    for name in COMPARED:
        colour = CONTROLLERS[name].colour
        both = [r for r in rows if r["controller"] == name and measured_kind(r) == predicted_kind(r) == "cycle"]
        am = [r["phi"]["measured"]["a"] for r in both]
        ap = [r["phi"]["predicted"]["a"] for r in both]
        fm = [r["phi"]["measured"]["w"] / (2 * math.pi) for r in both]
        fp = [r["phi"]["predicted"]["w"] / (2 * math.pi) for r in both]
        axes[0].loglog(am, ap, "o", color=colour, label=name, alpha=0.8)
        axes[1].loglog(fm, fp, "o", color=colour, label=name, alpha=0.8)
        crit = summary[name]["critical"]
        x = np.arange(len(crit)) + 0.08 * (COMPARED.index(name) - 3)
        axes[2].plot(x, [c["measured"] for c in crit], "o-", color=colour, label=f"{name} measured")
        axes[2].plot(x, [c["predicted"] for c in crit], "x--", color=colour)
    for ax, (lo, hi), band, what in (
        (axes[0], (1e-3, 1e3), 1.5, "s amplitude"),
        (axes[1], (1, 300), 1.25, "frequency (Hz)"),
    ):
        grid = np.array([lo, hi])
        ax.plot(grid, grid, "k-", lw=0.8)
        ax.plot(grid, grid * band, "k:", lw=0.8)
        ax.plot(grid, grid / band, "k:", lw=0.8)
        ax.set_xlabel(f"measured {what}")
        ax.set_ylabel(f"predicted {what}")
    axes[0].set_title("roll channel, cells with a cycle in both")
    axes[1].set_title("FFT peak of s against the balance's w")
    axes[2].set_xticks(range(len(S.SWEEP_DELAYS)), [f"{d} ms" for d in S.SWEEP_DELAYS])
    axes[2].set_yticks(range(len(S.SWEEP_LAGS) + 1), [_lag_text(i) for i in range(len(S.SWEEP_LAGS) + 1)])
    axes[2].set_xlabel("measurement delay")
    axes[2].set_ylabel("critical lag (ms): o measured, x predicted")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def page(rows, summary) -> str:
    head = (ROOT / "tools/describing_page.md").read_text()
    body = summary_table(summary) + ["## Every cell (roll channel)", ""]
    body += [
        "Each cell: `S` when the run succeeded (not diverged, every error in its monitored funnel once closed),",
        "then measured : predicted, each `div` (diverged), `rest` (s below 1e-3) or the amplitude of s and its",
        "frequency in Hz.",
        "",
    ]
    for name in COMPARED:
        body += grid_table(rows, name)
    return head.replace("{command}", COMMAND).replace("{summary}", "\n".join(body))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--check", action="store_true", help="print the summary, write nothing")
    p.add_argument("--from-json", action="store_true", help="render the page again from docs/results/describing.json")
    args = p.parse_args(argv)
    if args.from_json:
        stored = json.loads(DATA.read_text())
        rows, summary = stored["rows"], summarise(stored["rows"], stored["summary"])
    else:
        rows = S.validate(COMPARED)
        summary = summarise(rows)
    print("\n".join(summary_table(summary)))
    if args.check:
        return 0
    DATA.write_text(json.dumps({"rows": rows, "summary": summary}, indent=1, default=float) + "\n")
    figure(rows, summary, FIGURE)
    PAGE.write_text(page(rows, summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Sampled mutation testing of the compiled core with cosmic-ray (docs/mutation-testing.md). Not in CI.

A mutant of a compiled piece would recompile the numba kernel (a minute or more), so the mutants run
as plain Python (``NUMBA_DISABLE_JIT=1``, the same source) on the suite's fast tests. cosmic-ray lists
every mutation of the core modules (``GROUPS``); a seeded sample of ``--per-group`` mutations per group
is kept (the others are marked skipped in the session) and run twice:

- before: against the tests of ``BEFORE`` (the suite's tests of the core that are fast as plain Python);
- after: the survivors of ``before`` against ``AFTER`` (the tests that pin the core's definitions:
  tests/test_physics.py, tests/test_montecarlo_uncertainty.py, tests/test_metrics_definitions.py and
  every tests/test_*_lines.py).

The hand-written mutants (``HAND_MUTANTS``, one-line edits cosmic-ray has no operator for) run the same
way. Everything runs in a copy of the repository (``--work``), so the checkout is never mutated; the
tests must pass on that copy before any mutant runs. The report (per group: mutants, killed before,
killed after, the scores, every survivor with its diff, the wall time) is printed and written to
``<work>/report.json``.

    python tools/mutation.py                         # 10 mutants per group, seed 14
    python tools/mutation.py --per-group 40 --jobs 2 --seed 3
    python tools/mutation.py --recheck /tmp/quadtrack-mutation/report.json  # its survivors, after new tests

A run that times out, or a mutant that makes Python raise, counts as killed (cosmic-ray's rule).
"""

import argparse
import ast
import json
import os
import random
import shutil
import subprocess
import sys
import time
from pathlib import Path

from cosmic_ray.work_db import WorkDB, use_db
from cosmic_ray.work_item import TestOutcome, WorkerOutcome, WorkResult

REPO = Path(__file__).resolve().parents[1]
PYTHON = sys.executable
PKG = "src/quadtrack"

GROUPS = {
    "model": [
        "model/allocation.py",
        "model/attitude.py",
        "model/dynamics.py",
        "model/integrator.py",
        "model/plants.py",
        "model/paper_plant.py",
    ],
    "rigid body": [
        "model/rigid_body.py",
        "model/rotation.py",
        "model/rotors.py",
        "model/wind.py",
        "model/wrench.py",
    ],
    "control": [
        "control/cascade.py",
        "control/channel.py",
        "control/command_filter.py",
        "control/funnel.py",
        "control/geometric.py",
        "control/lqr.py",
        "control/observer.py",
        "control/reaching.py",
        "control/surfaces.py",
        "control/modules.py",
    ],
    "references": ["scenario/references.py"],
    "disturbances": ["scenario/disturbances.py"],
    "simulation": [
        "simulation/kernel.py",
        "simulation/monitor.py",
        "simulation/noise.py",
        "simulation/recorder.py",
        "simulation/run.py",
        "simulation/sensors.py",
        "simulation/step.py",
        "simulation/stepped.py",
    ],
    "metrics": ["simulation/metrics.py"],
    "montecarlo draws": ["montecarlo/draws.py", "montecarlo/uncertainty.py"],
    "validation": ["core/validation.py"],
}
"""The core modules by group (paths under src/quadtrack; a module moved into a subfolder is found there,
see ``_resolve``)."""

ONLY = {
    "montecarlo/draws.py": ("draw", "perturbed", "hardest"),
    "montecarlo/uncertainty.py": ("UncertaintyConfig",),
}
"""The definitions mutated in a module given here (the draws of a study, not its files nor its summary);
every definition of the other modules."""

EXCLUDED_OPERATORS = (
    "core/RemoveDecorator",
    "core/VariableInserter",
    "core/VariableReplacer",
    "core/ExceptionReplacer",
)
"""Removing ``@jit`` is no change as plain Python; the variable operators insert random names."""
_CRASHING = ("BitAnd", "BitOr", "BitXor", "LShift", "RShift", "FloorDiv", "Mod", "MatMul", "Is", "IsNot", "In", "NotIn")
_BITWISE = ("BitAnd", "BitOr", "BitXor", "LShift", "RShift")


def _meaningful(operator: str) -> bool:
    """Whether a mutation can change a number rather than only make Python raise: an arithmetic operator
    replaced by a bitwise one, floor division or modulo (a TypeError or a silent integer on floats),
    or a comparison by identity or membership, is not kept; the bitwise operators of the noise's
    generator are mutated among themselves and into arithmetic."""
    if operator in EXCLUDED_OPERATORS:
        return False
    parts = operator.split("_")
    if parts[0] in ("core/ReplaceBinaryOperator", "core/ReplaceComparisonOperator") and len(parts) == 3:
        return parts[2] not in _CRASHING or parts[1] in _BITWISE
    return True


_FAST = "-x -q -p no:cacheprovider"
_PRESETS = ("ppstsmc", "eerl", "ifpprl", "sta", "pid", "se3")  # the base presets (not their ablations)
_SLOW = (
    # minutes each as plain Python: whole scenarios on the rigid body, a long turbulence record
    "tests/test_rigid_body.py::test_every_controller_finishes_the_seed_normal_scenario_on_the_rigid_body",
    "tests/test_rigid_body.py::test_dryden_turbulence_has_its_intensity_and_correlation",
)
BEFORE = " ".join(
    [
        "tests/test_pieces.py",
        "tests/test_registry.py",
        "tests/test_validation.py",
        "tests/test_disturbances.py",
        "tests/test_wind.py",
        "tests/test_lag_aware.py",
        "tests/test_controller_units.py",
        "tests/test_rigid_body.py",
        *(f"--deselect {t}" for t in _SLOW),
        "tests/test_batch.py",
        *(
            f"tests/test_controllers.py::test_{name}"
            for name in (
                "reaching_law_matches_its_formula",
                "eerl_gain_fades_with_the_error",
                "geometric_errors_of_a_pure_yaw_offset",
                "geometric_errors_agree_with_euler_errors_to_first_order",
                "se3_matches_an_independent_implementation_of_lee_et_al",
            )
        ),
        *(
            f"tests/test_montecarlo.py::test_{name}"
            for name in (
                "draws_depend_on_the_seed_and_run_index_only",
                "the_plant_varies_and_the_controller_model_does_not",
            )
        ),
        *(
            f"tests/test_objects.py::test_{name}"
            for name in (
                "every_observer_starts_at_rest",
                "a_start_in_motion_on_limited_rotors_keeps_the_funnel",
                "a_controller_that_gives_up_returns_no_thrust",
                "the_units_refuse_arrays_of_the_wrong_shape",
                "an_own_controller_is_judged_by_the_same_monitor",
                "an_own_controller_that_outputs_nan_ends_as_non_finite",
            )
        ),
        *(
            f"tests/test_objects.py::test_the_stepped_loop_is_the_kernel_bit_for_bit[{p}-{n}]"
            for p in _PRESETS
            for n in ("exact", "noisy")
        ),
        *(f"tests/test_objects.py::test_every_preset_holds_hover_on_the_exact_model[{p}]" for p in _PRESETS),
        *(
            f"tests/test_objects.py::test_a_hand_loop_of_plant_and_controller_reproduces_simulate[{p}-seed]"
            for p in _PRESETS
        ),
    ]
)
"""The suite's tests of the core that are fast as plain Python: every unit and piece test, the
validation, disturbance, wind, rigid-body and controller-unit tests but the two slow ones (``_SLOW``), the
stepped loop against the kernel for the base presets; not the long seed and tuning runs. The tool
checks that they pass on the unmutated copy first (``_baseline``): a test id that no longer exists
would fail every mutant, which cosmic-ray counts as killed."""
AFTER = " ".join(
    [
        "tests/test_physics.py",
        "tests/test_montecarlo_uncertainty.py",
        "tests/test_metrics_definitions.py",
        *sorted(p.relative_to(REPO).as_posix() for p in (REPO / "tests").glob("test_*_lines.py")),
    ]
)
"""The tests that pin the core's definitions, run on the survivors of ``BEFORE``."""

HAND_MUTANTS = {
    "observer fed the commanded input": (
        "control/cascade.py",
        [("gu = u_seen[0] * cfg[K_GIN]", "gu = u[0] * cfg[K_GIN]"), ("gu = u_seen[c - 2]", "gu = u[c - 2]")],
    ),
    "noise on only with position noise": (
        "simulation/sensors.py",
        [("    for i in range(sigma.shape[0]):\n        if sigma[i]", "    for i in range(3):\n        if sigma[i]")],
    ),
    "inertia draws leave Iz unscaled": (
        "montecarlo/draws.py",
        [
            (
                'zip((L.P_IX, L.P_IY, L.P_IZ), ("ix_scale", "iy_scale", "iz_scale"))',
                'zip((L.P_IX, L.P_IY), ("ix_scale", "iy_scale"))',
            )
        ],
    ),
}
"""One-line edits cosmic-ray has no operator for, as text edits (file, [(old, new)])."""


def _resolve(root: Path, module: str) -> str:
    """The path (under ``root``) of the core module ``module`` (a path under src/quadtrack): where it is,
    or its one namesake in a subfolder of the package, for a module moved into one."""
    if (root / PKG / module).is_file():
        return f"{PKG}/{module}"
    found = sorted((root / PKG).glob(f"**/{module}"))
    if len(found) != 1:
        raise SystemExit(f"mutation.py: {module} is not in {root / PKG} ({len(found)} matches); update GROUPS")
    return found[0].relative_to(root).as_posix()


def _environment(work: Path) -> dict:
    return {
        **os.environ,
        "NUMBA_DISABLE_JIT": "1",
        "NUMBA_NUM_THREADS": "1",
        "PYTHONPATH": str(work / "src"),
        "PYTHONDONTWRITEBYTECODE": "1",
    }


def _pytest(tests: str) -> str:
    return f"{PYTHON} -m pytest {_FAST} {tests}"


def _copy(work: Path) -> None:
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".hypothesis")
    for name in ("src", "tests", "examples", "docs", "README.md", "pyproject.toml"):
        src = REPO / name
        if src.is_dir():
            shutil.copytree(src, work / name, ignore=ignore)
        else:
            shutil.copy2(src, work / name)


def _baseline(work: Path, suites: tuple, timeout: float) -> None:
    """Stop unless every test of ``suites`` passes on the unmutated copy: a test id that no longer exists,
    or a test already failing, would fail every mutant, and cosmic-ray would count it killed."""
    for tests in suites:
        run = subprocess.run(
            _pytest(tests).split(), cwd=work, env=_environment(work), capture_output=True, text=True, timeout=timeout
        )
        if run.returncode != 0:
            raise SystemExit(
                f"mutation.py: the tests fail on the unmutated code:\n{run.stdout[-3000:]}{run.stderr[-2000:]}"
            )


def _mutable_lines(path: Path, only=None) -> set:
    """Lines worth mutating: function bodies (of the definitions ``only`` if given) and module-level
    assignments without calls (constants), never docstrings nor the registry records."""
    tree = ast.parse(path.read_text())
    lines = set()

    def body_lines(node):
        body = node.body
        if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
            body = body[1:]  # the docstring
        for stmt in body:
            lines.update(range(stmt.lineno, stmt.end_lineno + 1))

    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and (only is None or node.name in only):
            body_lines(node)
        elif only is None and isinstance(node, ast.Assign) and not any(isinstance(n, ast.Call) for n in ast.walk(node)):
            lines.update(range(node.lineno, node.end_lineno + 1))
    return lines


def _config(work: Path, name: str, tests: str, timeout: float) -> Path:
    modules = [_resolve(work, m) for ms in GROUPS.values() for m in ms]
    text = "\n".join(
        [
            "[cosmic-ray]",
            f"module-path = {json.dumps(modules)}",
            f"timeout = {timeout}",
            "excluded-modules = []",
            f"test-command = {json.dumps(_pytest(tests))}",
            "",
            "[cosmic-ray.distributor]",
            'name = "local"',
            "",
        ]
    )
    path = work / f"{name}.toml"
    path.write_text(text)
    return path


def _cosmic_ray(work: Path, *args) -> None:
    subprocess.run(
        [str(Path(PYTHON).with_name("cosmic-ray")), *map(str, args)], cwd=work, env=_environment(work), check=True
    )


def _jobs(db: Path) -> list:
    """(job_id, module path, operator, start line, occurrence) of every mutation in the session."""
    with use_db(str(db), WorkDB.Mode.open) as wdb:
        return [
            (item.job_id, m.module_path.as_posix(), m.operator_name, m.start_pos[0], m.occurrence)
            for item in wdb.work_items
            for m in item.mutations
        ]


def _skip(db: Path, keep: set) -> None:
    """Mark every pending work item not in ``keep`` as skipped (cosmic-ray's outcome for filtered items)."""
    with use_db(str(db), WorkDB.Mode.open) as wdb:
        skipped = [item.job_id for item in wdb.pending_work_items if item.job_id not in keep]
        wdb.set_multiple_results(skipped, WorkResult(worker_outcome=WorkerOutcome.SKIPPED, output="not sampled"))


def _results(db: Path) -> dict:
    """job_id -> (killed, diff) of the mutants that ran (a timeout or an error counts as killed)."""
    with use_db(str(db), WorkDB.Mode.open) as wdb:
        return {
            j: (r.test_outcome != TestOutcome.SURVIVED, r.diff)
            for j, r in wdb.results
            if r.worker_outcome != WorkerOutcome.SKIPPED
        }


def _sample(work: Path, db: Path, per_group: int, seed: int) -> dict:
    """job_id -> (group, module, operator, line, occurrence) of a seeded sample of ``per_group`` mutations
    per group."""
    group_of = {_resolve(work, m): g for g, ms in GROUPS.items() for m in ms}
    only = {_resolve(work, m): names for m, names in ONLY.items()}
    lines = {m: _mutable_lines(work / m, only.get(m)) for m in group_of}
    candidates = {g: [] for g in GROUPS}
    # ordered by what names a mutation across sessions (job ids are random), so a seed gives one sample
    for job, module, operator, row, occurrence in sorted(_jobs(db), key=lambda j: j[1:]):
        if _meaningful(operator) and row in lines[module]:
            candidates[group_of[module]].append((job, (group_of[module], module, operator, row, occurrence)))
    rng = random.Random(seed)
    return {job: spec for items in candidates.values() for job, spec in rng.sample(items, min(per_group, len(items)))}


def _run_session(work: Path, config: Path, db: Path, keep: set, jobs: int) -> dict:
    """Run the mutants ``keep`` of the session ``db`` over ``jobs`` copies of ``work``; their results."""
    if not keep:
        return {}
    parts = [sorted(keep)[i::jobs] for i in range(jobs)]
    procs, dbs = [], []
    for i, part in enumerate(p for p in parts if p):
        copy = work.parent / f"{work.name}-job{i}"
        if copy.exists():
            shutil.rmtree(copy)
        shutil.copytree(work, copy)
        part_db = copy / db.name
        _skip(part_db, set(part))
        procs.append(
            subprocess.Popen(
                [str(Path(PYTHON).with_name("cosmic-ray")), "exec", config.name, db.name],
                cwd=copy,
                env=_environment(copy),
            )
        )
        dbs.append(part_db)
    for p in procs:
        p.wait()
    out = {}
    for part_db in dbs:
        out.update(_results(part_db))
    return out


def _hand_mutants(work: Path, timeout: float) -> dict:
    """Name -> (killed before, killed after, the first test that failed) of each mutant of
    ``HAND_MUTANTS``."""
    out = {}
    for name, (module, edits) in HAND_MUTANTS.items():
        copy = work.parent / f"{work.name}-hand"
        if copy.exists():
            shutil.rmtree(copy)
        shutil.copytree(work, copy, ignore=shutil.ignore_patterns("*.sqlite", "*-job*"))
        path = copy / _resolve(copy, module)
        text = path.read_text()
        for old, new in edits:
            assert text.count(old) == 1, (name, old)
            text = text.replace(old, new)
        path.write_text(text)
        verdict = []
        for tests in (BEFORE, AFTER):
            try:
                run = subprocess.run(
                    _pytest(tests).split(),
                    cwd=copy,
                    env=_environment(copy),
                    capture_output=True,
                    text=True,
                    timeout=timeout,
                    check=False,
                )
                failed = [line.split()[1] for line in run.stdout.splitlines() if line.startswith("FAILED")]
                verdict.append((run.returncode != 0, failed[:1]))
            except subprocess.TimeoutExpired:
                verdict.append((True, ["timeout"]))
        out[name] = {
            "killed_before": verdict[0][0],
            "killed_after": verdict[0][0] or verdict[1][0],
            "caught_by": verdict[0][1] if verdict[0][0] else verdict[1][1],
        }
    return out


def _study(work: Path, args) -> dict:
    """Sample, run before and after, and the report (without the hand-written mutants)."""
    _baseline(work, (BEFORE, AFTER), args.timeout)
    before_cfg = _config(work, "before", BEFORE, args.timeout)
    after_cfg = _config(work, "after", AFTER, args.timeout)
    _cosmic_ray(work, "init", before_cfg.name, "before.sqlite")
    shutil.copy(work / "before.sqlite", work / "after.sqlite")
    chosen = _sample(work, work / "before.sqlite", args.per_group, args.seed)
    before = _run_session(work, before_cfg, work / "before.sqlite", set(chosen), args.jobs)
    survivors = {j for j, (killed, _) in before.items() if not killed}
    after = _run_session(work, after_cfg, work / "after.sqlite", survivors, args.jobs)
    report = {"per_group": args.per_group, "seed": args.seed, "groups": {}, "survivors": []}
    for g in GROUPS:
        mine = [j for j, c in chosen.items() if c[0] == g]
        killed_before = sum(before[j][0] for j in mine)
        report["groups"][g] = {
            "mutants": len(mine),
            "killed_before": killed_before,
            "killed_after": killed_before + sum(after[j][0] for j in mine if j in after),
        }
    for j in sorted(survivors, key=lambda j: chosen[j]):
        if not after[j][0]:
            g, module, operator, row, occurrence = chosen[j]
            report["survivors"].append(
                {
                    "group": g,
                    "module": module,
                    "operator": operator,
                    "line": row,
                    "occurrence": occurrence,
                    "diff": before[j][1],
                }
            )
    return report


def _recheck(work: Path, args, report: dict) -> dict:
    """The survivors of an earlier ``report`` run again against ``AFTER`` (after tests were added): the
    ones now killed leave the survivors and count in their group's ``killed_after``."""
    _baseline(work, (AFTER,), args.timeout)
    after_cfg = _config(work, "after", AFTER, args.timeout)
    _cosmic_ray(work, "init", after_cfg.name, "after.sqlite")
    wanted = {(s["module"], s["operator"], s["occurrence"]): s for s in report["survivors"]}
    jobs = {
        job: wanted[(module, operator, occurrence)]
        for job, module, operator, _, occurrence in _jobs(work / "after.sqlite")
        if (module, operator, occurrence) in wanted
    }
    after = _run_session(work, after_cfg, work / "after.sqlite", set(jobs), args.jobs)
    for job, survivor in jobs.items():
        if after[job][0]:
            report["groups"][survivor["group"]]["killed_after"] += 1
            report["survivors"].remove(survivor)
    return report


def main(argv=None) -> int:
    """Run the sampled mutation study and print its report; returns 0."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--per-group", type=int, default=10, help="mutants sampled per group (default 10)")
    parser.add_argument("--seed", type=int, default=14, help="seed of the sample (default 14)")
    parser.add_argument("--jobs", type=int, default=1, help="mutants run at once (default 1)")
    parser.add_argument("--timeout", type=float, default=600.0, help="seconds before a test run counts as killed")
    parser.add_argument("--work", type=Path, default=Path("/tmp/quadtrack-mutation"), help="scratch folder")
    parser.add_argument("--no-hand-mutants", action="store_true", help="skip the hand-written mutants")
    parser.add_argument("--recheck", type=Path, help="a report.json whose survivors to run again against AFTER")
    args = parser.parse_args(argv)
    work = args.work.resolve()
    earlier = json.loads(args.recheck.read_text()) if args.recheck is not None else None  # before work is cleared
    start = time.monotonic()
    _copy(work)
    if earlier is not None:
        report = _recheck(work, args, earlier)
    else:
        report = _study(work, args)
    if not args.no_hand_mutants:
        report["hand_mutants"] = _hand_mutants(work, args.timeout)
    total = {k: sum(v[k] for v in report["groups"].values()) for k in ("mutants", "killed_before", "killed_after")}
    for v in (*report["groups"].values(), total):
        n = max(v["mutants"], 1)
        v["score_before"], v["score_after"] = v["killed_before"] / n, v["killed_after"] / n
    print(f"{'group':18} {'mutants':>7} {'before':>8} {'after':>8}")
    for g, v in {**report["groups"], "all": total}.items():
        n = max(v["mutants"], 1)
        print(f"{g:18} {v['mutants']:7d} {v['killed_before'] / n:8.0%} {v['killed_after'] / n:8.0%}")
    for s in report["survivors"]:
        print(f"\nsurvived: {s['module']}:{s['line']} {s['operator']}\n{s['diff']}")
    for name, v in report.get("hand_mutants", {}).items():
        print(
            f"hand mutant '{name}': killed before {v['killed_before']}, after {v['killed_after']}, "
            f"by {', '.join(v['caught_by']) or '-'}"
        )
    report["all"] = total
    report["wall_seconds"] = round(time.monotonic() - start)
    print(f"wall time: {report['wall_seconds']} s")
    (work / "report.json").write_text(json.dumps(report, indent=1))
    print(f"\nreport: {work / 'report.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

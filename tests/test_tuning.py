"""The robust tuning procedure (issue 11 item 7): objective, search space, determinism, resumption, and
the configuration ``quadtrack tune`` writes, flown by ``quadtrack simulate``."""

import json
from pathlib import Path

import numpy as np
import pytest

import quadtrack
from quadtrack import config as cfg
from quadtrack.cli import main
from quadtrack.config import FieldError, build_spec
from quadtrack.control.controllers import CONTROLLERS
from quadtrack.control.presets import PRESETS
from quadtrack.model.vehicles import VEHICLES
from quadtrack.montecarlo import StudyConfig, draw
from quadtrack.simulation.metrics import run_metrics, succeeded
from quadtrack.simulation.run import simulate, simulate_batch
from quadtrack.studies.scenario_sets import VEHICLE_LAG_SCALE, drawn_set, vehicle_study, with_design
from quadtrack.studies.tuning import (
    FAIL_PENALTY,
    SPACES,
    START,
    StateMismatch,
    cvar,
    gains_at,
    score,
    tune,
    unit_of,
)

STUDY = """
[plant]
rotor_min = 0.0
rotor_max = 15.0
[disturbance]
kind = "paper"
[simulation]
duration = 1.0
[uncertainty]
mass_scale = [0.75, 1.25]
inertia_scale = [0.75, 1.25]
disturbance_phase = [0.0, 6.283185307179586]
initial_position = [-0.3, 0.3]
initial_attitude = [-0.2, 0.2]
"""


@pytest.fixture
def study_file(tmp_path):
    path = tmp_path / "train.toml"
    path.write_text(STUDY)
    return path


def _train(path, runs=2, seed=0):
    return drawn_set(StudyConfig.model_validate(cfg.read(path)), runs, seed)


def _run(status="ok", late=0.5, errors=(0.1, 0.2, 0.3, 0.4), tilt=0.3, flown=1.0):
    return {
        "status": status,
        "valid_until": flown,
        "success": succeeded(0 if status == "ok" else 1, (late, None)),
        "funnel_worst_late": {"x": late, "psi": None},
        "mean_abs_error": dict(zip(("x", "y", "z", "psi"), errors)),
        "min_rotor_thrust": 1.0,
        "peak_rotor_thrust": 14.0,
        "peak_tilt": tilt,
    }


def test_cvar_is_the_mean_of_the_worst_share():
    assert cvar([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0], 0.8) == pytest.approx(9.5)  # worst 2 of 10
    assert cvar([3.0, 1.0, 2.0], 0.8) == 3.0  # ceil(0.2 x 3) = 1
    assert cvar([2.0], 0.8) == 2.0


def test_the_objective_keeps_success_as_a_constraint():
    ok = _run()
    s = score([ok, _run(errors=(0.2, 0.2, 0.2, 0.2))], ["a", "b"], 1.0)
    assert s.feasible and s.mean_error == pytest.approx(0.9) and s.cvar_error == pytest.approx(1.0)
    assert s.objective == pytest.approx(1.9)
    late = score([ok, _run(late=1.0)], ["a", "b"], 1.0)  # reached the band's edge once the funnel had closed
    tilted = score([ok, _run(tilt=0.61)], ["a", "b"], 1.0)  # outside the shared budget
    stopped = score([_run(status="funnel_exit", flown=0.0), _run(status="funnel_exit", flown=0.0)], ["a", "b"], 1.0)
    for bad in (late, tilted):
        assert not bad.feasible and bad.passed == 1 and bad.objective == pytest.approx(1.5 * FAIL_PENALTY + 2.0)
    assert "b: " in late.reason and "tilt" in tilted.reason and stopped.reason == "a: funnel_exit"
    assert stopped.objective == 4.0 * FAIL_PENALTY and stopped.mean_error is None
    assert s.objective < late.objective < stopped.objective  # any pass beats any failure; fewer failures win


def test_candidates_that_pass_nothing_are_graded_by_how_far_they_got():
    """J = FAIL_PENALTY (3 + mean shortfall): a run that flew longer, or completed nearer its funnel, ranks
    better, and every such candidate ranks below any that passes a scenario."""

    def none_passed(*runs):
        return score(list(runs), [str(i) for i in range(len(runs))], 10.0).objective

    early, late_stop = _run("state_limit", flown=1.0), _run("state_limit", flown=8.0)
    outside_far, outside_near = _run(late=3.0, flown=10.0), _run(late=1.5, flown=10.0)
    assert none_passed(early, early) == pytest.approx(FAIL_PENALTY * (3.0 + 0.95))
    assert none_passed(outside_near, outside_near) == pytest.approx(FAIL_PENALTY * (3.0 + 0.5 * 0.5 / 1.5))
    ranked = [
        none_passed(outside_near, outside_near),
        none_passed(outside_far, outside_far),
        none_passed(late_stop, late_stop),
        none_passed(early, late_stop),
        none_passed(early, early),
    ]
    assert ranked == sorted(ranked) and len(set(ranked)) == len(ranked)
    assert 3.0 * FAIL_PENALTY <= ranked[0] and ranked[-1] <= 4.0 * FAIL_PENALTY
    one_pass = score([_run(), early], ["a", "b"], 10.0).objective  # anything that passes one scenario is better
    assert one_pass < ranked[0]


@pytest.mark.parametrize("name", tuple(CONTROLLERS))
def test_unit_coordinates_invert_the_ranges(name):
    u = np.linspace(0.0, 1.0, sum(len(sp) for sp in SPACES[name].values()))
    np.testing.assert_allclose(unit_of(name, gains_at(name, u)), u, atol=1e-12)
    start = unit_of(name, START[name])  # the search starts at the paper-tuned gains, inside the cube
    assert all(0.0 <= v <= 1.0 for v in start)


def test_toml_dumps_reads_back_exactly(tmp_path):
    data = {"a": 1, "b": {"x": 0.1 + 0.2, "y": [1.0, -2.5e-07], "s": 'q"uote', "t": True, "n": None, "c": {"z": 3.0}}}
    (tmp_path / "x.toml").write_text(cfg.dumps(data))
    back = cfg.read(tmp_path / "x.toml")
    assert back == {
        "a": 1,
        "b": {"x": 0.30000000000000004, "y": [1.0, -2.5e-07], "s": 'q"uote', "t": True, "c": {"z": 3.0}},
    }


def test_the_held_out_set_shares_no_draw_with_training(study_file):
    train = _train(study_file, runs=3)
    test = train.after(StudyConfig.model_validate(cfg.read(study_file)), 4)
    assert test.parts[0].runs == range(3, 7) and test.names()[0] == "held-out[3]"
    x0 = {tuple(s.x0) for s in train.specs("pid")}
    assert x0.isdisjoint(tuple(s.x0) for s in test.specs("pid"))


@pytest.mark.parametrize("name", tuple(CONTROLLERS))
def test_tuning_is_seeded_and_resumes_where_it_stopped(name, study_file, tmp_path):
    train = _train(study_file)
    whole = tune(name, train, evaluations=6, population=2, seed=3)
    again = tune(name, train, evaluations=6, population=2, seed=3)
    assert whole.gains == again.gains and whole.history == again.history and len(whole.history) == 3
    assert all(b <= a for a, b in zip(whole.history, whole.history[1:]))  # the best so far
    state = tmp_path / f"{name}.state.json"
    first = tune(name, train, evaluations=2, population=2, seed=3, state=state)  # "interrupted" after one
    assert first.history == whole.history[:1] and len(json.loads(state.read_text())["generations"]) == 1
    resumed = tune(name, train, evaluations=6, population=2, seed=3, state=state)
    assert resumed.gains == whole.gains and resumed.history == whole.history and resumed.metrics == whole.metrics
    with pytest.raises(StateMismatch, match="seed"):
        tune(name, train, evaluations=6, population=2, seed=4, state=state)
    other = tune(name, train, evaluations=6, population=2, seed=4)
    assert other.history != whole.history  # the paper matters


def test_tune_writes_a_configuration_simulate_flies_as_it_is(study_file, tmp_path):
    out, flown = tmp_path / "tuned", tmp_path / "flown.json"
    argv = ["tune", "sta", "--scenarios", str(study_file), "--runs", "2", "--evaluations", "4", "--population", "2"]
    assert main([*argv, "--held-out-runs", "3", "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    result = summary["controllers"]["sta"]
    assert main(["simulate", str(out / "sta.toml"), "--json", str(flown), "--quiet"]) == 0
    assert json.loads(flown.read_text())["metrics"] == result["toml_run"]
    # the written gains, flown over the training scenarios, give the tuned metrics exactly
    design = cfg.load(out / "sta.toml").controller.design()
    train = _train(study_file)
    batch = simulate_batch(with_design(train.specs("sta"), design), train.settings)
    again = [run_metrics(batch.metrics[j], int(batch.status[j]), train.settings.dt) for j in range(len(train))]
    assert dict(zip(train.names(), again)) == result["metrics"]
    assert result["held_out"]["tuned"]["scenarios"] == 3 and "| sta | " in (out / "report.md").read_text()
    # a rerun continues from the state (here: nothing left to do) and gives the same summary
    assert main([*argv, "--held-out-runs", "3", "--out", str(out), "--quiet"]) == 0
    assert json.loads((out / "summary.json").read_text()) == summary


def test_tune_pools_the_scenarios_of_several_files(study_file, tmp_path, capsys):
    """--scenarios A B: --runs scenarios of each file, one set; the held-out set pools them alike, at
    run indices after the training's; files that do not share [simulation] are refused in one line."""
    circle = tmp_path / "circle.toml"
    circle.write_text(STUDY + '[reference]\nkind = "circle"\n')
    out = tmp_path / "tuned"
    argv = ["tune", "pid", "--scenarios", str(study_file), str(circle), "--runs", "2", "--evaluations", "2"]
    assert main([*argv, "--population", "2", "--held-out-runs", "1", "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert [(p["label"], p["runs"]) for p in summary["training"]] == [("train", [0, 2]), ("circle", [2, 4])]
    assert [(p["label"], p["runs"]) for p in summary["held_out"]] == [
        ("held-out:train", [4, 5]),
        ("held-out:circle", [5, 6]),
    ]
    assert list(summary["controllers"]["pid"]["metrics"]) == ["train[0]", "train[1]", "circle[2]", "circle[3]"]
    pooled = _train(study_file).specs("pid") + _train(circle, runs=4).specs("pid")[2:]
    assert [s.structure.reference for s in pooled] == [0, 0, 2, 2]
    assert len({tuple(s.x0) for s in pooled}) == 4  # every scenario its own draw
    longer = tmp_path / "longer.toml"
    longer.write_text(STUDY.replace("duration = 1.0", "duration = 2.0"))
    assert (
        main(["tune", "pid", "--scenarios", str(study_file), str(longer), "--evaluations", "2", "--population", "2"])
        == 2
    )
    err = capsys.readouterr().err
    assert "--scenarios: the files must share their [simulation] settings" in err and len(err.splitlines()) == 1


def test_tune_command_refuses_bad_budgets(capsys, study_file):
    for bad in ("1", "two"):
        assert main(["tune", "se3", "--evaluations", bad]) == 2
        assert "--evaluations: must be a whole number >= 2" in capsys.readouterr().err
    assert main(["tune", "se3", "--evaluations", "5", "--population", "2"]) == 2
    assert "--evaluations (5) must be a multiple of --population (2), e.g. 4" in capsys.readouterr().err
    for bad in ("-1", "1.5"):
        assert main(["tune", "se3", "--seed", bad]) == 2
        assert "--seed: must be a whole number in [0, 2**63)" in capsys.readouterr().err
    assert main(["tune", "nope"]) == 2


def test_a_scenario_set_refuses_starts_outside_a_funnel_the_law_needs(study_file):
    study_file.write_text(study_file.read_text().replace("[-0.3, 0.3]", "[-0.9, 0.9]"))
    train = _train(study_file)
    with pytest.raises(FieldError, match="initial_position"):
        train.check("ppstsmc-robust")  # the paper's funnel: it starts at rho0 = 0.7 m on x
    train.check("ppstsmc")  # its funnel opens from the first error


LAG_AWARE = ("ppstsmc-lag", "ppstsmc-lag-indi", "se3-indi")
"""The records whose defaults are their tuning on the realistic vehicle (examples/realistic-tuned/), not the
robust one: they were not tuned on the robust distributions (docs/lag-aware.md)."""
COMPARED = tuple(n for n, r in CONTROLLERS.items() if r.compared)
"""The controllers tuned by the common procedures (the LQR is not: its record says why)."""
ROBUST_TUNED = tuple(n for n in COMPARED if n not in LAG_AWARE)
DEFAULTS_FROM = {n: "realistic-tuned" if n in LAG_AWARE else "robust-tuned" for n in CONTROLLERS}


@pytest.mark.parametrize("folder", ["robust-tuned", "robust-tuned-varied"])
@pytest.mark.parametrize("name", ROBUST_TUNED)
def test_the_published_robust_gains_fly_as_they_are(name, folder):
    """examples/<folder>/<controller>.toml (docs/tuning.md): a configuration of that controller on the
    [0, 15] N rotors, whose nominal run succeeds."""
    config = cfg.load(Path(__file__).resolve().parents[1] / "examples" / folder / f"{name}.toml")
    assert config.controller.name == name and (config.plant.rotor_min, config.plant.rotor_max) == (0.0, 15.0)
    settings = config.simulation.settings()
    run = simulate(build_spec(config), settings, record=False)
    assert run_metrics(run.metrics[0], int(run.status[0]), settings.dt)["success"]


@pytest.mark.parametrize("name", COMPARED)
def test_the_gains_tuned_on_the_realistic_vehicle_fly_it_as_they_are(name):
    """examples/realistic-tuned/<controller>.toml (docs/tuning.md): that controller on the realistic seed
    vehicle (rigid body, 15 ms rotor lag, aerodynamics, sensor noise), whose nominal run succeeds."""
    config = cfg.load(Path(__file__).resolve().parents[1] / "examples" / "realistic-tuned" / f"{name}.toml")
    assert config.controller.name == name and (config.plant.kind, config.plant.rotors.tau_m) == ("rigid_body", 0.015)
    assert config.plant.sensors.noise_position > 0.0
    settings = config.simulation.settings()
    run = simulate(build_spec(config), settings, record=False)
    assert run_metrics(run.metrics[0], int(run.status[0]), settings.dt)["success"]


@pytest.mark.parametrize("name", COMPARED)
def test_the_presets_defaults_are_the_published_robust_gains(name):
    """The preset ``name`` flies the gains of examples/robust-tuned/<name>.toml (its record's robust gain set;
    ``ppstsmc-lag``'s: examples/realistic-tuned/): the TOML's run without its gain tables is the same run, to
    the bit; ``<name>-papertuned`` flies others (``ppstsmc-lag`` has no paper-tuned set: ``ppstsmc-papertuned``)."""
    other = f"{name}-papertuned" if f"{name}-papertuned" in PRESETS else "ppstsmc-papertuned"
    _published_gains_are(DEFAULTS_FROM[name], name, name, other)


def _published_gains_are(folder: str, name: str, preset: str, other: str):
    """examples/<folder>/<name>.toml flown as it is and by ``preset`` without its gain tables: the same run,
    to the bit; by ``other`` without them: another."""
    data = cfg.read(Path(__file__).resolve().parents[1] / "examples" / folder / f"{name}.toml")
    assert data["controller"]["name"] == name
    untabled = {k: v for k, v in data["controller"].items() if k not in ("outer", "inner")}
    runs = []
    for controller in (data["controller"], {**untabled, "name": preset}, {**untabled, "name": other}):
        config = cfg.Config.model_validate({**data, "controller": controller})
        settings = config.simulation.settings()
        run = simulate(build_spec(config), settings, record=False)
        runs.append(run_metrics(run.metrics[0], int(run.status[0]), settings.dt))
    assert runs[1] == runs[0]
    assert runs[2]["mean_abs_error"] != runs[0]["mean_abs_error"]


@pytest.mark.parametrize("name", COMPARED)
def test_the_realistic_gain_sets_are_the_published_realistic_lag_tuning(name):
    """``<name>-realistic`` flies the gains of examples/realistic-lag-tuned/<name>.toml (the tuning on
    examples/realistic-lag-tune.toml): the TOML's run without its gain tables, flown by that preset, is the
    same run, to the bit, and the default preset's is another."""
    _published_gains_are("realistic-lag-tuned", name, f"{name}-realistic", name)


def test_the_example_training_files_draw_the_rotors_and_the_reference():
    """examples/robust-tune-varied.toml spreads the new draws over their ranges; every tuning example
    file is a study every controller can be tuned on (its draws inside the funnels the laws need)."""
    examples = Path(__file__).resolve().parents[1] / "examples"
    varied = StudyConfig.model_validate(cfg.read(examples / "robust-tune-varied.toml"))
    draws = drawn_set(varied, 32, 0).parts[0]
    values = draw(varied.uncertainty, draws.seed, draws.runs)
    for column, (lo, hi) in (
        ("rotor_limit_scale", (0.85, 1.15)),
        ("reference_amplitude_scale", (0.5, 1.5)),
        ("reference_speed_scale", (0.75, 1.5)),
    ):
        assert lo <= values[column].min() < values[column].max() <= hi and np.ptp(values[column]) > 0.5 * (hi - lo)
    for file in ("robust-tune.toml", "robust-tune-varied.toml", "realistic-tune.toml", "montecarlo-realistic.toml"):
        study = drawn_set(StudyConfig.model_validate(cfg.read(examples / file)), 32, 0)
        for name in CONTROLLERS:
            study.check(name)


@pytest.mark.parametrize("vehicle", tuple(VEHICLES))
def test_a_vehicles_scenarios_draw_its_own_rotor_lag(vehicle):
    """``tune --vehicle``'s distribution flies the vehicle's rigid body, its lag drawn around the preset's."""
    study = vehicle_study(vehicle)
    tau_m = VEHICLES[vehicle]["rotors"]["tau_m"]
    assert study.plant.kind == "rigid_body" and study.plant.vehicle == vehicle and study.plant.rotors.tau_m == tau_m
    d = draw(study.uncertainty, 0, range(200))
    lag, delay = d["plant.rotors.tau_m"], d["plant.sensors.delay"]
    assert VEHICLE_LAG_SCALE[0] * tau_m <= lag.min() < lag.max() <= VEHICLE_LAG_SCALE[1] * tau_m
    assert set(np.unique(delay)) == {0, 1, 2}


def test_tune_vehicle_tunes_on_that_vehicle(tmp_path, capsys):
    out = tmp_path / "tuned"
    argv = ["tune", "se3", "--vehicle", "cf21B_500", "--runs", "2", "--evaluations", "2", "--population", "2"]
    assert main([*argv, "--held-out-runs", "1", "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert [p["study"]["plant"]["vehicle"] for p in summary["training"] + summary["held_out"]] == ["cf21B_500"] * 2
    assert summary["held_out"][0]["runs"] == [2, 3]  # after the training's draws
    text = (out / "se3.toml").read_text()
    assert text.startswith("# se3 tuned by quadtrack tune on --vehicle cf21B_500 --runs 2")
    assert cfg.load(out / "se3.toml").plant.vehicle == "cf21B_500"
    assert main([*argv, "--scenarios", str(out / "se3.toml")]) == 2
    assert "--vehicle and --scenarios: give one" in capsys.readouterr().err
    with pytest.raises(ValueError, match="unknown vehicle 'nope'"):
        vehicle_study("nope")


VEHICLE_TUNED = sorted((Path(__file__).resolve().parents[1] / "examples" / "vehicle-tuned").glob("*/*.toml"))


def test_the_gains_tuned_for_each_vehicle_fly_it_as_they_are():
    """examples/vehicle-tuned/<vehicle>/<controller>.toml (docs/tuning.md, "Tuned for your vehicle"): each
    names its vehicle and controller and flies; every tuning succeeds in the nominal run of the hummingbird
    and the iris, and on ``cf21B_500`` every one but EERL's."""
    configs = [cfg.load(p) for p in VEHICLE_TUNED]
    assert len(configs) == 4 * 9 + 3 * 7
    assert all((c.plant.vehicle, c.controller.name) == (p.parent.name, p.stem) for c, p in zip(configs, VEHICLE_TUNED))
    runs = quadtrack.simulate_many(configs)
    failed = {(p.parent.name, p.stem) for p, r in zip(VEHICLE_TUNED, runs) if not r.metrics["success"]}
    assert {f for f in failed if f[0] in ("hummingbird", "iris", "cf21B_500")} == {("cf21B_500", "eerl")}

"""The module gives what `pathsafe eval` prints, on every committed scenario and every
formulation x solver pair of this build under both capsule rules (where the backend takes the
rule), and for the certified exact law, --criterion exact and the human-motion options."""

import concurrent.futures
import math

import numpy as np
import pytest

import pathsafe
from conftest import ROOT, SCENARIOS, eval_json

# eval reports its 11th cycle (10 warm-up cycles): the module's loop does the same, so a
# warm-started backend is compared at the same point of its history.
EVAL_WARMUP = 10


def module_eval(scenario_file, formulation, solver, **options):
    sc = pathsafe.load_scenario(scenario_file)
    cycle = pathsafe.SafetyCycle(sc.robot, formulation=formulation, solver=solver, t_react=sc.t_react,
                                 t_comm=sc.t_comm, max_obstacles=max(1, len(sc.obstacles)), **options)
    for _ in range(EVAL_WARMUP + 1):
        out = cycle.update(sc.q, sc.qdot, sc.obstacles, task=sc.task)
    return sc, out


def assert_same(cli, out, has_obstacles):
    assert str(out.status) == cli["status"]
    assert out.delta == pytest.approx(cli["delta"], abs=1e-12)
    np.testing.assert_allclose(out.qdot, cli["qdot"], rtol=0, atol=1e-12)
    if has_obstacles:
        assert out.min_clearance == pytest.approx(cli["min_distance"], abs=1e-12)
    else:
        assert cli["min_distance"] is None and math.isinf(out.min_clearance)
    assert out.binding == cli["binding"]
    if "exact_upper" in cli:
        assert out.certificate is not None
        assert out.certificate.upper == pytest.approx(cli["exact_upper"], abs=1e-12)
        assert out.certificate.evaluations == cli["bound_evaluations"]
    else:
        assert out.certificate is None
    if cli["status"] != "optimal":
        assert out.reason == cli["reason"]


def cases():
    for scenario in SCENARIOS:
        for formulation, solver in pathsafe.available_pairs():
            for rule in ("nearest", "sound"):
                if pathsafe.supports(formulation, solver, rule):
                    yield pytest.param(scenario, formulation, solver, rule,
                                       id=f"{scenario.stem}-{formulation}-{solver}-{rule}")


def has_task(scenario):
    return pathsafe.load_scenario(scenario).task is not None


CASES = list(cases())


@pytest.fixture(scope="module")
def cli_answers():
    """`pathsafe eval --json` of every case with a task where it needs one, run two at a time
    (the processes are independent; this only shortens the wall time)."""
    todo = [c.values for c in CASES if not (c.values[1] in ("eq11", "eq12") and not has_task(c.values[0]))]
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        answers = pool.map(lambda c: eval_json(c[0].relative_to(ROOT), c[1], c[2], "--capsule-rule", c[3]), todo)
        return dict(zip(todo, answers))


@pytest.mark.parametrize("scenario,formulation,solver,rule", CASES)
def test_every_scenario_and_pair_agrees_with_eval(cli_answers, scenario, formulation, solver, rule):
    if formulation in ("eq11", "eq12") and not has_task(scenario):
        with pytest.raises(ValueError, match="task"):
            module_eval(scenario, formulation, solver, capsule_rule=rule)
        return
    cli = cli_answers[(scenario, formulation, solver, rule)]
    sc, out = module_eval(scenario, formulation, solver, capsule_rule=rule)
    assert_same(cli, out, bool(sc.obstacles))


OPTION_CASES = [
    ("eq14", "closed-form", ["--human-motion", "worst-case", "--capsule-rule", "sound"],
     dict(human_motion="worst-case", capsule_rule="sound")),
    ("eq14", "closed-form", ["--human-motion", "measured", "--capsule-rule", "sound", "--human-speed", "1.0",
                             "--sensing-uncertainty", "0.02", "--intrusion", "0.01"],
     dict(human_motion="measured", capsule_rule="sound", human_speed=1.0, sensing_uncertainty=0.02, intrusion=0.01)),
    ("exact", "native", ["--exact-tol", "1e-2"], dict(exact_tol=1e-2)),
    ("eq12", "closed-form", ["--criterion", "exact", "--capsule-rule", "sound"],
     dict(criterion="exact", capsule_rule="sound")),
    ("eq11", "native", ["--criterion", "exact", "--capsule-rule", "sound"],
     dict(criterion="exact", capsule_rule="sound")),
]


@pytest.mark.parametrize("scenario", ["data/scenarios/fig3.json", "data/scenarios/fig3_moving.json",
                                      "data/scenarios/contact.json"])
@pytest.mark.parametrize("formulation,solver,flags,options", OPTION_CASES,
                         ids=[f"{c[0]}-{'-'.join(c[2][:2])}" for c in OPTION_CASES])
def test_cli_options_agree_with_eval(scenario, formulation, solver, flags, options):
    if not pathsafe.supports(formulation, solver, options.get("capsule_rule", "nearest")):
        pytest.skip(f"{formulation}/{solver} not in this build")
    if formulation in ("eq11", "eq12") and not has_task(ROOT / scenario):
        pytest.skip("no task in this scenario (the error is tested above)")
    cli = eval_json(scenario, formulation, solver, *flags)
    sc, out = module_eval(ROOT / scenario, formulation, solver, **options)
    assert_same(cli, out, bool(sc.obstacles))


def test_every_backend_of_the_build_is_reachable():
    pairs = pathsafe.available_pairs()
    assert {s for _, s in pairs} == set(pathsafe.backends())
    assert {"closed-form", "native"} <= set(pathsafe.backends())
    for name, built in pathsafe.BUILD.items():
        if name in ("glpk", "ipopt", "nlopt"):
            assert any(s.startswith(name) for s in pathsafe.backends()) == built

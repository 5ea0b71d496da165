"""Bad input raises the error the command line reports, with the same message: files and
fields as pathsafe.InputError (a ValueError), options as pathsafe.OptionError (a ValueError);
arrays of the wrong dtype are a TypeError and of the wrong shape a ValueError, naming the argument."""

import json

import numpy as np
import pytest

import pathsafe
from conftest import ROOT, cli_error

FIG3 = ROOT / "data" / "scenarios" / "fig3.json"


def fig3_dict():
    d = json.loads(FIG3.read_text())
    d["robot"] = str((FIG3.parent / d["robot"]).resolve())
    return d


BAD_FIELDS = [
    ("obstacles", lambda d: d["obstacles"].append({"capsule": {"a": [0, 0, 0], "b": [0, 0, 1], "radius": -0.1}})),
    ("q_deg", lambda d: d.__setitem__("q_deg", d["q_deg"][:-1])),
    ("qdot_deg_s", lambda d: d.__setitem__("qdot_deg_s", [1, 2, "x", 4, 5, 6])),
    ("t_comm", lambda d: d.__setitem__("t_comm", -1.0)),
    ("unknown", lambda d: d.__setitem__("unknown_key", 1)),
]


@pytest.mark.parametrize("field,spoil", BAD_FIELDS, ids=[b[0] for b in BAD_FIELDS])
def test_bad_scenario_file_raises_the_clis_message(tmp_path, field, spoil):
    d = fig3_dict()
    spoil(d)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(d))
    message = cli_error("eval", bad, "--formulation", "eq14", "--solver", "closed-form")
    with pytest.raises(pathsafe.InputError) as caught:
        pathsafe.load_scenario(bad)
    assert str(caught.value) == message
    assert isinstance(caught.value, ValueError)
    assert caught.value.file == str(bad)
    assert caught.value.field and caught.value.field in message


@pytest.mark.parametrize("field,spoil", BAD_FIELDS, ids=[b[0] for b in BAD_FIELDS])
def test_bad_scenario_dict_names_the_field(field, spoil):
    d = fig3_dict()
    spoil(d)
    with pytest.raises(pathsafe.InputError) as caught:
        pathsafe.load_scenario(d)
    assert caught.value.field in str(caught.value)


def test_missing_file_and_bad_robot_dict():
    with pytest.raises(pathsafe.InputError, match="file"):
        pathsafe.load_scenario(ROOT / "data" / "no_such.json")
    robot = json.loads((ROOT / "data" / "robots" / "abb_irb140.json").read_text())
    assert pathsafe.load_robot(robot).dof == 6
    robot["joints"][2]["braking_time"] = -0.5
    with pytest.raises(pathsafe.InputError, match=r"joints\[2\]\.braking_time"):
        pathsafe.load_robot(robot)


BAD_OPTIONS = [
    (["--formulation", "eq99", "--solver", "closed-form"], dict(formulation="eq99", solver="closed-form")),
    (["--formulation", "eq14", "--solver", "cplex"], dict(formulation="eq14", solver="cplex")),
    (["--formulation", "eq14", "--solver", "closed-form", "--capsule-rule", "fuzzy"],
     dict(formulation="eq14", solver="closed-form", capsule_rule="fuzzy")),
    (["--formulation", "eq11", "--solver", "closed-form"], dict(formulation="eq11", solver="closed-form")),
    (["--formulation", "exact", "--solver", "native", "--exact-tol", "2"],
     dict(formulation="exact", solver="native", exact_tol=2.0)),
    (["--formulation", "eq14", "--solver", "closed-form", "--criterion", "exact"],
     dict(formulation="eq14", solver="closed-form", criterion="exact")),
    (["--formulation", "eq14", "--solver", "closed-form", "--human-motion", "running"],
     dict(formulation="eq14", solver="closed-form", human_motion="running")),
    (["--formulation", "eq14", "--solver", "closed-form", "--human-speed", "-1"],
     dict(formulation="eq14", solver="closed-form", human_speed=-1.0)),
]


@pytest.mark.parametrize("flags,options", BAD_OPTIONS, ids=[" ".join(b[0][1::2]) for b in BAD_OPTIONS])
def test_bad_option_raises_the_clis_message(fig3, flags, options):
    message = cli_error("eval", FIG3.relative_to(ROOT), *flags)
    with pytest.raises(pathsafe.OptionError) as caught:
        pathsafe.SafetyCycle(fig3.robot, **options)
    assert str(caught.value) == message
    assert isinstance(caught.value, ValueError)


def test_eq11_without_a_task_is_refused(fig3):
    cycle = pathsafe.SafetyCycle(fig3.robot, formulation="eq12", solver="closed-form")
    with pytest.raises(ValueError, match="task"):
        cycle.update(fig3.q, fig3.qdot, fig3.obstacles)


@pytest.mark.parametrize("bad", [np.zeros(5), np.zeros((6, 1)), np.zeros(7), [0.0] * 5])
def test_wrong_shape_is_a_value_error_naming_the_argument(fig3, bad):
    cycle = pathsafe.SafetyCycle(fig3.robot)
    with pytest.raises(ValueError, match=r"q: expected shape \(6,\)"):
        cycle.update(bad, fig3.qdot, fig3.obstacles)
    with pytest.raises(ValueError, match=r"qdot_nom: expected shape \(6,\)"):
        cycle.update(fig3.q, bad, fig3.obstacles)
    with pytest.raises(ValueError, match="q: expected shape"):
        fig3.robot.points(bad)


@pytest.mark.parametrize("dtype", [np.float32, np.int64, np.complex128, object])
def test_wrong_dtype_is_a_type_error(fig3, dtype):
    cycle = pathsafe.SafetyCycle(fig3.robot)
    with pytest.raises(TypeError, match="q: expected a float64 array"):
        cycle.update(np.zeros(6, dtype=dtype), fig3.qdot, fig3.obstacles)
    with pytest.raises(TypeError, match="float64"):
        fig3.robot.task_jacobian(np.zeros(6, dtype=dtype))


def test_obstacles_must_be_obstacles_or_points(fig3):
    cycle = pathsafe.SafetyCycle(fig3.robot)
    with pytest.raises(TypeError, match="obstacles"):
        cycle.update(fig3.q, fig3.qdot, [1, 2, 3])
    with pytest.raises(ValueError, match=r"obstacles: expected shape \(m, 3\)"):
        cycle.update(fig3.q, fig3.qdot, np.zeros((2, 4)))
    with pytest.raises(ValueError, match="radius"):
        pathsafe.Obstacle.capsule([0, 0, 0], [0, 0, 1], -0.1)


def test_lists_of_numbers_are_taken(fig3):
    cycle = pathsafe.SafetyCycle(fig3.robot)
    a = cycle.update(list(fig3.q), list(fig3.qdot), fig3.obstacles)
    b = cycle.update(fig3.q, fig3.qdot, fig3.obstacles)
    assert a.delta == b.delta

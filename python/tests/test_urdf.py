"""Robots in the URDF form from Python: a sidecar file or dict loads the same chain as the
manufacturer DH file, and a scenario with it gives the same delta."""

import json

import numpy as np
import pytest

import pathsafe
from conftest import ROOT

ROBOTS = ROOT / "data" / "robots"


def test_urdf_sidecar_file_and_dict_give_the_manufacturer_chain():
    dh = pathsafe.load_robot(ROBOTS / "abb_irb140_manufacturer.json")
    from_file = pathsafe.load_robot(ROBOTS / "abb_irb140_urdf.json")
    sidecar = json.loads((ROBOTS / "abb_irb140_urdf.json").read_text())
    from_dict = pathsafe.load_robot(sidecar, base_dir=ROBOTS)
    assert dh.form == "dh" and dh.urdf is None
    for robot in (from_file, from_dict):
        assert robot.form == "urdf"
        assert robot.urdf["tip"] == "tool0"
        q = np.radians([30, 20, -30, 40, 50, -20])
        assert np.allclose(robot.points(q), dh.points(q), atol=1e-9, rtol=0)
        assert np.allclose(robot.task_jacobian(q), dh.task_jacobian(q), atol=1e-9, rtol=0)


def test_urdf_scenario_gives_the_manufacturer_delta():
    dh = pathsafe.load_scenario(ROOT / "data" / "scenarios" / "irb140_manufacturer_pose.json")
    urdf = pathsafe.load_scenario(ROOT / "data" / "scenarios" / "irb140_urdf_pose.json")
    for formulation, solver in (("eq14", "closed-form"), ("eq11", "native")):
        deltas = []
        for sc in (dh, urdf):
            cycle = pathsafe.SafetyCycle(sc.robot, formulation=formulation, solver=solver)
            deltas.append(cycle.update(sc.q, sc.qdot, sc.obstacles, task=sc.task).delta)
        assert deltas[0] > 0
        assert deltas[1] == pytest.approx(deltas[0], abs=1e-9)


def test_bad_sidecar_names_the_field():
    with pytest.raises(pathsafe.InputError, match="braking_time"):
        pathsafe.load_robot({"urdf": "abb_irb140.urdf", "tip": "tool0"}, base_dir=ROBOTS)

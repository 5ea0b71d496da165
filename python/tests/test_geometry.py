"""Kinematics, Jacobians and rows as arrays, checked against each other and against the cycle:
finite differences of the chain points give the point and task Jacobians, link segments are the
chain points, and the closed form of eq. (15) over the rows' arrays E, f, t_b gives the cycle's δ."""

import json

import numpy as np
import pytest

import pathsafe
from conftest import ROOT, SCENARIOS

H = 1e-6  # finite-difference step [rad]: central differences err by ~H² ≈ 1e-12


def fd_points(robot, q):
    """d(points)/dq by central differences, shape (point_count, 3, dof)."""
    cols = []
    for j in range(robot.dof):
        e = np.zeros(robot.dof)
        e[j] = H
        cols.append((robot.points(q + e) - robot.points(q - e)) / (2 * H))
    return np.stack(cols, axis=-1)


@pytest.mark.parametrize("scenario", SCENARIOS[:6], ids=lambda p: p.stem)
def test_point_and_task_jacobians_are_the_derivatives_of_the_points(scenario):
    sc = pathsafe.load_scenario(scenario)
    robot, q = sc.robot, sc.q
    dP = fd_points(robot, q)
    P = robot.points(q)
    assert P.shape == (robot.point_count, 3)
    for link in range(1, robot.link_count + 1):
        J = robot.point_jacobian(q, link, P[link])
        assert J.shape == (3, robot.dof)
        np.testing.assert_allclose(J, dP[link], atol=1e-7)
    Jt = robot.task_jacobian(q)
    assert Jt.shape == (6, robot.dof)
    np.testing.assert_allclose(Jt[:3], dP[robot.link_count], atol=1e-7)
    np.testing.assert_allclose(robot.task_jacobian(q, position_only=True), Jt[:3])
    position, rotation = robot.tcp_pose(q)
    np.testing.assert_allclose(position, P[-1])
    np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-12)


def test_link_segments_are_consecutive_chain_points(fig3):
    seg = fig3.robot.link_segments(fig3.q)
    P = fig3.robot.points(fig3.q)
    assert seg.shape == (fig3.robot.link_count, 2, 3)
    np.testing.assert_array_equal(seg[:, 0], P[:-1])
    np.testing.assert_array_equal(seg[:, 1], P[1:])


def test_braking_times_are_running_maxima(fig3):
    robot = fig3.robot
    tb = robot.braking_times(0.1, 0.05)
    joint = np.array([j.braking_time for j in robot.joints])
    np.testing.assert_allclose(tb[: robot.dof], np.maximum.accumulate(joint) + 0.15)


@pytest.mark.parametrize("scenario", SCENARIOS, ids=lambda p: p.stem)
def test_eq15_over_the_row_arrays_is_the_cycles_delta(scenario):
    sc = pathsafe.load_scenario(scenario)
    rows = sc.robot.constraint_rows(sc.q, sc.obstacles, "nearest", sc.t_react, sc.t_comm)
    m = len(rows["f"])
    assert rows["E"].shape == (m, sc.robot.dof)
    assert rows["t_b"].shape == rows["f"].shape == rows["link"].shape == (m,)
    assert np.all(rows["cone_weight"] == 0.0)  # nearest: linear rows only
    a = rows["t_b"] * (rows["E"] @ sc.qdot)
    moving = a > 1e-12
    delta = min([1.0, *(rows["f"][moving] / a[moving])])
    out = pathsafe.SafetyCycle(sc.robot, t_react=sc.t_react, t_comm=sc.t_comm).update(sc.q, sc.qdot, sc.obstacles)
    if str(out.status) == "optimal":
        assert out.delta == pytest.approx(delta, abs=1e-9)
    if out.binding is not None:
        k = out.binding["row"]
        assert rows["link"][k] == out.binding["link"] and rows["obstacle"][k] == out.binding["obstacle"]
        assert rows["f"][k] / a[k] == pytest.approx(out.delta, abs=1e-9)


def test_cycle_rows_are_the_rows_at_its_state(fig3):
    cycle = pathsafe.SafetyCycle(fig3.robot, capsule_rule="sound")
    cycle.update(fig3.q, fig3.qdot, fig3.obstacles)
    mine = fig3.robot.constraint_rows(fig3.q, fig3.obstacles, "sound")
    theirs = cycle.rows()
    for key in ("E", "f", "t_b", "cone_weight"):
        np.testing.assert_array_equal(mine[key], theirs[key])
    assert np.any(theirs["cone_weight"] > 0) and "corner" in theirs["kind"]


def test_obstacles_as_a_point_array(fig3):
    points = np.array([o.c0 for o in fig3.obstacles if o.is_point])
    cycle = pathsafe.SafetyCycle(fig3.robot)
    a = cycle.update(fig3.q, fig3.qdot, points)
    b = cycle.update(fig3.q, fig3.qdot, [pathsafe.Obstacle.point(p) for p in points])
    assert a.delta == b.delta and a.binding == b.binding


def test_link_radius_is_the_obstacles_grown_by_it():
    robot = json.loads((ROOT / "data" / "robots" / "abb_irb140.json").read_text())
    bare = pathsafe.load_robot(robot)
    np.testing.assert_array_equal(bare.link_radius, np.zeros(bare.link_count))
    robot["link_radius"] = [0.03] * bare.link_count
    capsules = pathsafe.load_robot(robot)
    np.testing.assert_array_equal(capsules.link_radius, np.full(bare.link_count, 0.03))
    sc = pathsafe.load_scenario(ROOT / "data" / "scenarios" / "fig3.json")
    grown = [pathsafe.Obstacle.capsule(o.c0, o.c1, o.radius + 0.03) for o in sc.obstacles]
    mine = capsules.constraint_rows(sc.q, sc.obstacles, "sound")
    theirs = bare.constraint_rows(sc.q, grown, "sound")
    for key in ("E", "f", "t_b", "cone_weight", "link", "obstacle"):
        np.testing.assert_array_equal(mine[key], theirs[key])
    assert mine["min_clearance"] == theirs["min_clearance"]
    robot["link_radius"] = [0.03, -0.01, 0, 0, 0, 0]
    with pytest.raises(pathsafe.InputError, match=r"link_radius\[1\]"):
        pathsafe.load_robot(robot)

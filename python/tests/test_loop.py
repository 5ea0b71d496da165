"""A control loop from Python: every 4 ms state of the benchmark's case-study window through one
SafetyCycle per law, with invariants checked at every cycle (0 <= δ <= 1, a stop commands q̇ = 0,
q̇ = δ q̇_nom for eq. 14), and the time per update reported in µs from Python (the whole call)
beside the cycle's own solve_time_us. Times are printed, never asserted."""

import time

import numpy as np
import pytest

import pathsafe

LAWS = [("eq14", "closed-form", "nearest"), ("eq14", "closed-form", "sound"), ("exact", "native", "sound"),
        ("eq11", "native", "nearest")]


def states():
    if not hasattr(pathsafe, "benchmark_states"):
        pytest.skip("the benchmark states need pathsafe::sim (Ceres) in this build")
    return pathsafe.benchmark_states(robot="irb140", count=250)


@pytest.fixture(scope="module")
def window():
    return states()


@pytest.mark.parametrize("formulation,solver,rule", LAWS, ids=["-".join(x) for x in LAWS])
def test_cycle_loop_from_python(window, formulation, solver, rule):
    robot = window["robot"]
    cycle = pathsafe.SafetyCycle(robot, formulation=formulation, solver=solver, capsule_rule=rule,
                                 t_react=0.1, t_comm=0.1)
    q, qdot, obstacles, tasks = window["q"], window["qdot_nom"], window["obstacles"], window["pose_task"]
    for k in range(min(20, len(q))):  # warm-up: caches, the backend's own warm start
        cycle.update(q[k], qdot[k], obstacles[k], task=tasks[k])
    deltas, solve_us = [], []
    start = time.perf_counter()
    for k in range(len(q)):
        out = cycle.update(q[k], qdot[k], obstacles[k], task=tasks[k])
        assert 0.0 <= out.delta <= 1.0
        if not out.status.solved:
            assert out.delta == 0.0 and not np.any(out.qdot)
        elif formulation in ("eq14", "exact"):
            np.testing.assert_allclose(out.qdot, out.delta * qdot[k], rtol=0, atol=1e-12)
        deltas.append(out.delta)
        solve_us.append(out.solve_time_us)
    per_call = (time.perf_counter() - start) / len(q) * 1e6
    print(f"\n{formulation}/{solver}/{rule}: {len(q)} cycles, {per_call:.1f} us per update() from Python, "
          f"C++ solve_time_us median {np.median(solve_us):.1f} (min delta {min(deltas):.3f})")
    assert min(deltas) < 1.0  # the window holds the operator's closest approach: some row binds

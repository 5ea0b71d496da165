#!/usr/bin/env python3
"""Writes the reference scenarios, data/reference/scenarios/*.json (the scenario format of docs/conventions.md).

Independent of the library on purpose (plain Python, no numpy): standard-DH forward
kinematics Rz(theta) Tz(d) Tx(a) Rx(alpha) and the geometric Jacobian of the flange, so that
task.xdot = J(q) qdot and x_des are computed outside the code under test. It checks itself
against the stored xdot of data/scenarios/fig3_wrist_bent.json and iiwa_pose.json (1e-12).

    python3 data/reference/make_scenarios.py      # from the repository root

The answers for these scenarios are made by scripts/regenerate-references.sh, not here.
"""

import copy
import json
import math
import os

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.path.join(ROOT, "data", "reference", "scenarios")
IRB = "../../robots/abb_irb140.json"
IIWA = "../../robots/kuka_iiwa14.json"


def load(path):
    with open(os.path.normpath(os.path.join(ROOT, path))) as f:
        return json.load(f)


def matmul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def dh(theta, d, a, alpha):
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]]


def frames(robot, q_deg):
    T = [[1 if i == j else 0 for j in range(4)] for i in range(4)]
    out = [T]
    for j, q in zip(robot["joints"], q_deg):
        T = matmul(T, dh(math.radians(q + j["theta_offset_deg"]), j["d"], j["a"], math.radians(j["alpha_deg"])))
        out.append(T)
    return out


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def twist(robot, q_deg, qdot_deg_s):
    """J(q) qdot of the flange, [v; w] in the base frame."""
    F = frames(robot, q_deg)
    p = [F[-1][i][3] for i in range(3)]
    v, w = [0.0] * 3, [0.0] * 3
    for k, qd in enumerate(qdot_deg_s):
        z = [F[k][i][2] for i in range(3)]
        o = [F[k][i][3] for i in range(3)]
        jv = cross(z, [p[i] - o[i] for i in range(3)])
        for i in range(3):
            v[i] += jv[i] * math.radians(qd)
            w[i] += z[i] * math.radians(qd)
    return v + w


def pose(robot, q_deg):
    """Flange position and quaternion [w, x, y, z]."""
    T = frames(robot, q_deg)[-1]
    R = [row[:3] for row in T[:3]]
    tr = R[0][0] + R[1][1] + R[2][2]
    if tr > 0:
        s = 2 * math.sqrt(1 + tr)
        qt = [0.25 * s, (R[2][1] - R[1][2]) / s, (R[0][2] - R[2][0]) / s, (R[1][0] - R[0][1]) / s]
    else:
        i = max(range(3), key=lambda k: R[k][k])
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2 * math.sqrt(1 + R[i][i] - R[j][j] - R[k][k])
        qt = [0.0] * 4
        qt[0] = (R[k][j] - R[j][k]) / s
        qt[1 + i] = 0.25 * s
        qt[1 + j] = (R[j][i] + R[i][j]) / s
        qt[1 + k] = (R[k][i] + R[i][k]) / s
    return [T[i][3] for i in range(3)], qt


def quat_mul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return [w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2]


def scenario(notes, robot_path, q_deg, qdot_deg_s, obstacles, space="pose", x_des=None, K=5.0, t_react=0.0, t_comm=0.0):
    robot = load(os.path.join("data", "reference", "scenarios", robot_path))
    xdot = twist(robot, q_deg, qdot_deg_s)
    task = {"space": space, "xdot": xdot if space == "pose" else xdot[:3]}
    if x_des is not None:
        task["x_des"] = x_des
    task["K"] = K
    return {"notes": notes, "robot": robot_path, "q_deg": q_deg, "qdot_deg_s": qdot_deg_s, "obstacles": obstacles,
            "t_react": t_react, "t_comm": t_comm, "task": task}


def current_pose(robot_path, q_deg, offset=(0.0, 0.0, 0.0), rotation=None):
    """x_des = the flange pose at q, moved by `offset` [m] and turned by `rotation` (axis, deg)."""
    robot = load(os.path.join("data", "reference", "scenarios", robot_path))
    p, qt = pose(robot, q_deg)
    if rotation is not None:
        axis, deg = rotation
        n = math.sqrt(sum(c * c for c in axis))
        h = math.radians(deg) / 2
        qt = quat_mul([math.cos(h)] + [math.sin(h) * c / n for c in axis], qt)
    return {"position": [p[i] + offset[i] for i in range(3)], "quaternion_wxyz": qt}


def self_check():
    for name in ("fig3_wrist_bent", "iiwa_pose"):
        sc = load(os.path.join("data", "scenarios", name + ".json"))
        robot = load(os.path.normpath(os.path.join("data", "scenarios", sc["robot"])))
        got = twist(robot, sc["q_deg"], sc["qdot_deg_s"])
        assert max(abs(a - b) for a, b in zip(got, sc["task"]["xdot"])) < 1e-12, name
        p, qt = pose(robot, sc["q_deg"])
        ref = sc["task"]["x_des"]
        assert max(abs(a - b) for a, b in zip(p, ref["position"])) < 1e-12, name
        sign = 1 if qt[0] * ref["quaternion_wxyz"][0] >= 0 else -1
        assert max(abs(sign * a - b) for a, b in zip(qt, ref["quaternion_wxyz"])) < 1e-12, name


def from_data(name, notes):
    """A scenario of data/scenarios/, its robot path rewritten for this folder."""
    sc = copy.deepcopy(load(os.path.join("data", "scenarios", name + ".json")))
    sc["robot"] = "../../robots/" + os.path.basename(sc["robot"])
    sc["notes"] = notes + " Copy of data/scenarios/" + name + ".json."
    return sc


def main():
    self_check()
    fig3 = load("data/scenarios/fig3.json")
    fig3_obstacles = fig3["obstacles"]
    q_bent = [20, -20, 40, 0, 30, 0]
    qdot_fig3 = [100, 20, 50, 0, 10, 10]
    irb = load("data/robots/abb_irb140.json")
    tcp_bent, _ = pose(irb, q_bent)
    v_bent = twist(irb, q_bent, qdot_fig3)[:3]
    speed = math.sqrt(sum(c * c for c in v_bent))
    ahead = [tcp_bent[i] + 0.03 * v_bent[i] / speed for i in range(3)]  # 3 cm ahead of the TCP

    iiwa_q = [10, 35, -15, -70, 20, 50, 0]
    iiwa_qdot = [20, 15, -10, -25, 15, 20, 10]
    iiwa = load("data/robots/kuka_iiwa14.json")
    iiwa_tcp, _ = pose(iiwa, iiwa_q)
    iiwa_v = twist(iiwa, iiwa_q, iiwa_qdot)[:3]
    iiwa_speed = math.sqrt(sum(c * c for c in iiwa_v))
    iiwa_dir = [c / iiwa_speed for c in iiwa_v]

    scenarios = {
        "irb140_fig3_pose": from_data(
            "fig3", "IRB 140, Fig. 3 state, pose task, 3 points + 2 capsules. q5 = 0 is a wrist singularity: eq12 "
            "must be singular (a stop)."),
        "irb140_wrist_bent_pose": from_data(
            "fig3_wrist_bent", "IRB 140, q5 = 30 deg (non-singular 6x6 J), pose task with x_des = current pose "
            "(epsilon = 0), 3 points + 2 capsules: every formulation is feasible; the Fig. 3 timing state."),
        "irb140_wrist_bent_position": scenario(
            "IRB 140 at the fig3_wrist_bent state with a position-only task (3x6 J: redundant for eq11, singular "
            "for eq12), x_des = current position displaced 1 cm along -z (K epsilon != 0), 3 points + 2 capsules.",
            IRB, q_bent, qdot_fig3, fig3_obstacles, space="position",
            x_des=current_pose(IRB, q_bent, offset=(0.0, 0.0, -0.01))),
        "irb140_near_singular": scenario(
            "IRB 140 with q5 = 0.5 deg: the 6x6 J is non-singular but ill-conditioned (smallest singular value "
            "~ 1e-3), so eq12's J^-1 amplifies K epsilon; x_des = current pose turned 2 deg about the base z "
            "axis, 3 points + 2 capsules.",
            IRB, [20, -20, 40, 0, 0.5, 0], qdot_fig3, fig3_obstacles,
            x_des=current_pose(IRB, [20, -20, 40, 0, 0.5, 0], rotation=([0.0, 0.0, 1.0], 2.0))),
        "irb140_infeasible_feedback": scenario(
            "IRB 140 at the fig3_wrist_bent state, a point 3 cm ahead of the TCP in its direction of motion and "
            "x_des 4 cm beyond the TCP toward it (K = 5): K epsilon alone drives the TCP at the point, so eq11 "
            "and eq12 are infeasible at every delta (a stop); eq14 and exact do not use the task.",
            IRB, q_bent, qdot_fig3, [{"point": ahead}],
            x_des=current_pose(IRB, q_bent, offset=tuple(0.04 * c / speed for c in v_bent))),
        "irb140_contact_forearm": from_data(
            "contact_forearm", "IRB 140, a point exactly on the moving forearm (link 4): delta = 0, optimal."),
        "irb140_contact_tangential": from_data(
            "contact", "IRB 140, a point exactly on link 2, whose ends move perpendicular to it: delta = 1 "
            "(every row's coefficient is below the 1e-12 zero threshold)."),
        "irb140_free_space": scenario(
            "IRB 140, Fig. 3 state (q5 = 30 deg), a point 5 m above the base and a capsule 4 m away: "
            "delta = 1 for every formulation.",
            IRB, q_bent, qdot_fig3,
            [{"point": [0.0, 0.0, 5.0]}, {"capsule": {"a": [4.0, 0.0, -1.0], "b": [4.0, 0.0, 1.0], "radius": 0.2}}],
            x_des=current_pose(IRB, q_bent)),
        "iiwa_pose": from_data(
            "iiwa_pose", "LBR iiwa 14 (7 DOF, braking times assumed), pose task (6x7 J: eq12 singular, eq11 "
            "redundant with speed limits), one capsule near the flange."),
        "iiwa_position": scenario(
            "LBR iiwa 14 at the iiwa_pose state, position task (3x7 J, four redundant directions), x_des = "
            "current position, a point 15 cm ahead of the flange, a capsule beside the elbow and t_react = "
            "0.05 s, t_comm = 0.1 s (added to every braking time).",
            IIWA, iiwa_q, iiwa_qdot,
            [{"point": [iiwa_tcp[i] + 0.15 * iiwa_dir[i] for i in range(3)]},
             {"capsule": {"a": [0.45, 0.15, 0.4], "b": [0.8, 0.15, 0.4], "radius": 0.05}}],
            space="position", x_des=current_pose(IIWA, iiwa_q), t_react=0.05, t_comm=0.1),
        "iiwa_infeasible_feedback": scenario(
            "LBR iiwa 14 at the iiwa_pose state, a point 3 cm ahead of the flange and x_des 4 cm beyond it "
            "(K = 5): eq11 infeasible (a stop), eq14 and exact feasible.",
            IIWA, iiwa_q, iiwa_qdot, [{"point": [iiwa_tcp[i] + 0.03 * iiwa_dir[i] for i in range(3)]}],
            x_des=current_pose(IIWA, iiwa_q, offset=tuple(0.04 * c for c in iiwa_dir))),
    }
    os.makedirs(OUT, exist_ok=True)
    for name, sc in sorted(scenarios.items()):
        with open(os.path.join(OUT, name + ".json"), "w") as f:
            f.write(json.dumps(sc, indent=2) + "\n")
        print("wrote", os.path.relpath(os.path.join(OUT, name + ".json"), ROOT))


if __name__ == "__main__":
    main()

// Kinematics and the safety rows as NumPy arrays: chain points, link segments, point and task
// Jacobians (kinematics.hpp) and the rows of eqs. (8)-(9) in joint space, t_b E q̇ ≤ f
// (constraints.hpp). E is formed here from the library's row coefficients and point Jacobians:
// E_k = g_aᵀ J_a + g_bᵀ J_b, the linear part; a `sound` row adds the norm term w ‖v(s)‖.

#include <vector>

#include "arrays.hpp"
#include "bindings.hpp"
#include "pathsafe/constraints.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/link_obstacles.hpp"

namespace pathsafe::python {

namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Kinematics kinematics_at(const Robot& robot, const py::handle& q) {
  Kinematics kin;
  forward_kinematics(robot, joint_vector(q, "q", robot.dof()), kin);
  return kin;
}

void check_link(const Kinematics& kin, int link) {
  if (link < 1 || link > kin.link_count())
    throw py::value_error("link: must be in 1.." + std::to_string(kin.link_count()) + ", got " + std::to_string(link));
}

RowMatrix jacobian_of(const Kinematics& kin, int link, const Vector3& p) {
  PointJacobian J;
  point_jacobian(kin, link, p, J);
  return J;
}

const char* kind_name(RowKind k) { return k == RowKind::Start ? "start" : k == RowKind::End ? "end" : "corner"; }

}  // namespace

/// The rows as arrays (also the cycle's rows(), cycle.cpp).
py::dict rows_dict(const Kinematics& kin, const ConstraintSet& rows) {
  const int m = rows.size();
  const int n = kin.dof;
  RowMatrix E = RowMatrix::Zero(m, n);
  Eigen::VectorXd f(m), tb(m), w(m), cone_s(m);
  std::vector<int> link(static_cast<size_t>(m)), obstacle(static_cast<size_t>(m));
  py::list kind;
  for (int k = 0; k < m; ++k) {
    const ConstraintRow& r = rows[k];
    E.row(k) = r.g_a.transpose() * jacobian_of(kin, r.link, kin.point[static_cast<size_t>(r.link - 1)]) +
               r.g_b.transpose() * jacobian_of(kin, r.link, kin.point[static_cast<size_t>(r.link)]);
    f[k] = r.f;
    tb[k] = r.braking_time;
    w[k] = r.cone_weight;
    cone_s[k] = r.cone_s;
    link[static_cast<size_t>(k)] = r.link;
    obstacle[static_cast<size_t>(k)] = r.obstacle;
    kind.append(kind_name(r.kind));
  }
  py::dict d;
  d["E"] = matrix_array(E);
  d["f"] = to_array(f);
  d["t_b"] = to_array(tb);
  d["cone_weight"] = to_array(w);
  d["cone_s"] = to_array(cone_s);
  d["link"] = py::array_t<int>(static_cast<py::ssize_t>(m), link.data());
  d["obstacle"] = py::array_t<int>(static_cast<py::ssize_t>(m), obstacle.data());
  d["kind"] = kind;
  d["min_clearance"] = rows.clearance.min_clearance;
  return d;
}

void bind_robot_geometry(py::class_<Robot>& robot) {
  robot
      .def("points", [](const Robot& r, const py::object& q) {
            const Kinematics kin = kinematics_at(r, q);
            RowMatrix P(kin.point_count(), 3);
            for (int k = 0; k < kin.point_count(); ++k) P.row(k) = kin.point[static_cast<size_t>(k)].transpose();
            return matrix_array(P);
          }, py::arg("q"), "Chain points o_0..o_n (and the TCP) in the base frame [m], shape (point_count, 3).")
      .def("link_segments", [](const Robot& r, const py::object& q) {
            const Kinematics kin = kinematics_at(r, q);
            py::array_t<double> out({kin.link_count(), 2, 3});
            for (int i = 0; i < kin.link_count(); ++i)
              for (int e = 0; e < 2; ++e)
                for (int c = 0; c < 3; ++c) out.mutable_at(i, e, c) = kin.point[static_cast<size_t>(i + e)][c];
            return out;
          }, py::arg("q"), "Link i+1 as the segment [r_a, r_b] = [P_i, P_i+1] [m], shape (link_count, 2, 3).")
      .def("tcp_pose", [](const Robot& r, const py::object& q) {
            const Kinematics kin = kinematics_at(r, q);
            return py::make_tuple(to_array(kin.tcp()), matrix_array(RowMatrix(kin.tcp_rotation)));
          }, py::arg("q"), "(position [m] shape (3,), rotation shape (3, 3)) of the TCP (flange without a tool).")
      .def("point_jacobian", [](const Robot& r, const py::object& q, int link, const py::object& p) {
            const Kinematics kin = kinematics_at(r, q);
            check_link(kin, link);
            return matrix_array(jacobian_of(kin, link, vector3(p, "p")));
          }, py::arg("q"), py::arg("link"), py::arg("p"),
          "Jacobian of point p [m] carried by link (1-based), shape (3, dof) [m/rad].")
      .def("task_jacobian", [](const Robot& r, const py::object& q, bool position_only) {
            const Kinematics kin = kinematics_at(r, q);
            TaskJacobian J;
            task_jacobian(kin, position_only, J);
            return matrix_array(RowMatrix(J));
          }, py::arg("q"), py::arg("position_only") = false,
          "Geometric TCP Jacobian, rows [v; w], shape (6, dof) (or (3, dof) for a position task).")
      .def("constraint_rows", [](const Robot& r, const py::object& q, const py::object& obstacles,
                                 const std::string& capsule_rule, double t_react, double t_comm) {
            if (capsule_rule != "nearest" && capsule_rule != "sound")
              throw py::value_error("capsule_rule: unknown capsule rule '" + capsule_rule + "'; valid: nearest, sound");
            const CapsuleRule rule = capsule_rule == "sound" ? CapsuleRule::Sound : CapsuleRule::Nearest;
            const Kinematics kin = kinematics_at(r, q);
            std::vector<Obstacle> obs;
            obstacles_from(obstacles, obs);
            const int count = static_cast<int>(obs.size());
            ConstraintSet rows(rows_needed(kin.link_count(), count, rule));
            std::vector<Obstacle> seen(static_cast<size_t>(kin.link_count() * count));
            assemble_rows(kin, braking_times(r, t_react, t_comm), link_obstacles(r, obs.data(), count, seen.data()), rule,
                          rows);
            return rows_dict(kin, rows);
          }, py::arg("q"), py::arg("obstacles"), py::arg("capsule_rule") = "nearest", py::arg("t_react") = 0.0,
          py::arg("t_comm") = 0.0,
          "The safety rows t_b E q̇ + w ‖v(s)‖ ≤ f at q (eqs. 8-9 and the capsule rule) as a dict: E (m, dof) [m], "
          "f (m,) [m²], t_b (m,) [s], cone_weight (m,) [s·m], cone_s (m,), link, obstacle (m,) int, kind (list of "
          "'start' | 'end' | 'corner'), min_clearance [m]. Each link sees the obstacles grown by its link_radius.");
}

}  // namespace pathsafe::python

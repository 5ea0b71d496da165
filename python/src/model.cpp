// The model objects: Robot (with its joints), Obstacle, Task, Scenario, and the loaders of
// robot and scenario files or dicts. The loaders are the library's (pathsafe/io.hpp): the same
// validation and the same messages as the command line, as pathsafe.InputError.

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>

#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "pathsafe/io.hpp"
#include "pathsafe/robot.hpp"
#include "pathsafe/scenario.hpp"

namespace pathsafe::python {

namespace {

// A dict goes through the same JSON reader as a file: dumped, then parsed with a source name
// whose folder anchors a relative robot path.
std::string json_text(const py::dict& d) { return py::module_::import("json").attr("dumps")(d).cast<std::string>(); }

// base_dir: None (the working folder), a str or an os.PathLike.
std::string dict_source(const char* what, const py::object& base_dir) {
  const std::filesystem::path dir =
      base_dir.is_none() ? std::filesystem::current_path() : std::filesystem::path(py::str(base_dir).cast<std::string>());
  return (dir / (std::string("<") + what + " dict>")).string();
}

Robot robot_from(const py::object& source, const py::object& base_dir) {
  if (py::isinstance<py::dict>(source)) return parse_robot(json_text(source), dict_source("robot", base_dir));
  const std::string path = py::str(source);  // str or os.PathLike
  py::gil_scoped_release release;
  return load_robot(path);
}

Scenario scenario_from(const py::object& source, const py::object& base_dir) {
  if (py::isinstance<py::dict>(source)) return parse_scenario(json_text(source), dict_source("scenario", base_dir));
  const std::string path = py::str(source);
  py::gil_scoped_release release;
  return load_scenario(path);
}

py::object optional_number(const std::optional<double>& x) { return x ? py::cast(*x) : py::none(); }

void bind_robot(py::module_& m) {
  py::class_<DhJoint>(m, "DhJoint",
                      "One joint: standard DH geometry (Table I; zero for a URDF robot), braking time and limits; SI "
                      "units, radians (metres for a prismatic joint).")
      .def_readonly("a", &DhJoint::a, "a [m]")
      .def_readonly("d", &DhJoint::d, "d [m]")
      .def_readonly("alpha", &DhJoint::alpha, "alpha [rad]")
      .def_readonly("theta_offset", &DhJoint::theta_offset, "theta offset [rad]")
      .def_readonly("braking_time", &DhJoint::braking_time, "t_b of this joint [s]")
      .def_property_readonly("qdot_max", [](const DhJoint& j) { return optional_number(j.qdot_max); },
                             "speed limit [rad/s] or None")
      .def_property_readonly("q_min", [](const DhJoint& j) { return optional_number(j.q_min); }, "[rad] or None")
      .def_property_readonly("q_max", [](const DhJoint& j) { return optional_number(j.q_max); }, "[rad] or None")
      .def_readonly("prismatic", &DhJoint::prismatic, "moves along its axis (URDF robots only)");

  py::class_<Robot> robot(m, "Robot",
                          "A serial arm, DH (Table I) or a URDF chain; load it with load_robot().");
  robot.def_readonly("name", &Robot::name)
      .def_property_readonly("form", [](const Robot& r) { return r.chain ? "urdf" : "dh"; }, "'dh' or 'urdf'")
      .def_property_readonly("urdf", [](const Robot& r) -> py::object {
            if (!r.chain) return py::none();
            return py::dict(py::arg("file") = r.chain->urdf, py::arg("base") = r.chain->base,
                            py::arg("tip") = r.chain->tip);
          }, "{'file', 'base', 'tip'} of a URDF robot (the file as an absolute path), or None")
      .def_readonly("joints", &Robot::joints, "list of DhJoint")
      .def_property_readonly("dof", &Robot::dof)
      .def_property_readonly("link_count", &Robot::link_count, "n links, plus one for the tool")
      .def_property_readonly("point_count", &Robot::point_count, "chain points o_0..o_n (and the TCP)")
      .def_property_readonly("has_tool", &Robot::has_tool)
      .def_property_readonly("tool", [](const Robot& r) -> py::object {
            return r.tool ? py::object(to_array(*r.tool)) : py::object(py::none());
          }, "TCP offset in the flange frame [m], shape (3,), or None")
      .def_property_readonly("link_radius", [](const Robot& r) {
            Eigen::VectorXd out(r.link_count());
            for (int i = 1; i <= r.link_count(); ++i) out[i - 1] = r.radius_of_link(i);
            return to_array(out);
          }, "capsule radius r_i of links 1..link_count [m], shape (link_count,); 0 where the file declares none")
      .def("braking_times", [](const Robot& r, double t_react, double t_comm) {
            const BrakingTimes tb = braking_times(r, t_react, t_comm);
            Eigen::VectorXd out(r.link_count());
            for (int i = 1; i <= r.link_count(); ++i) out[i - 1] = tb.link[static_cast<size_t>(i)];
            return to_array(out);
          }, py::arg("t_react") = 0.0, py::arg("t_comm") = 0.0,
          "t_b,i of links 1..link_count [s], shape (link_count,): max over joints j <= i, plus t_react + t_comm")
      .def("__repr__", [](const Robot& r) {
        return "<pathsafe.Robot '" + r.name + "', " + std::to_string(r.dof()) + " joints" +
               (r.has_tool() ? ", tool>" : ">");
      });
  bind_robot_geometry(robot);
}

void bind_obstacle(py::module_& m) {
  py::class_<Obstacle> o(m, "Obstacle", "A point or a capsule (axis c0-c1, radius) with optional measured velocities.");
  o.def_static("point", [](const py::object& p, const py::object& v) {
         if (v.is_none()) return Obstacle::point(vector3(p, "p"));
         return Obstacle::point(vector3(p, "p"), vector3(v, "v"));
       }, py::arg("p"), py::arg("v") = py::none(), "A point obstacle [m], optionally with its velocity [m/s].")
      .def_static("capsule", [](const py::object& a, const py::object& b, double radius, const py::object& v_a,
                                const py::object& v_b) {
         if (!(radius >= 0.0)) throw py::value_error("radius: must be >= 0 [m], got " + std::to_string(radius));
         if (v_a.is_none() != v_b.is_none()) throw py::value_error("v_a, v_b: give both or neither");
         if (v_a.is_none()) return Obstacle::capsule(vector3(a, "a"), vector3(b, "b"), radius);
         return Obstacle::capsule(vector3(a, "a"), vector3(b, "b"), radius, vector3(v_a, "v_a"), vector3(v_b, "v_b"));
       }, py::arg("a"), py::arg("b"), py::arg("radius"), py::arg("v_a") = py::none(), py::arg("v_b") = py::none(),
       "A capsule: axis a-b [m], radius [m], optionally the velocities of its axis ends [m/s].")
      .def_property_readonly("is_point", &Obstacle::is_point)
      .def_property_readonly("c0", [](const Obstacle& x) { return to_array(x.c0); }, "the point or first axis end [m]")
      .def_property_readonly("c1", [](const Obstacle& x) { return to_array(x.c1); }, "second axis end [m]")
      .def_readonly("radius", &Obstacle::radius, "[m]")
      .def_property_readonly("v0", [](const Obstacle& x) { return to_array(x.v0); }, "[m/s]")
      .def_property_readonly("v1", [](const Obstacle& x) { return to_array(x.v1); }, "[m/s]")
      .def_readonly("has_velocity", &Obstacle::has_velocity)
      .def("__repr__", [](const Obstacle& x) {
        return std::string("<pathsafe.Obstacle ") + (x.is_point() ? "point>" : "capsule>");
      });
}

void bind_task(py::module_& m) {
  py::enum_<TaskSpace>(m, "TaskSpace").value("Pose", TaskSpace::Pose).value("Position", TaskSpace::Position);
  py::class_<Task>(m, "Task", "x', the desired pose and K of eqs. (11)-(12).")
      .def(py::init([](const std::string& space, const py::object& xdot, const py::object& K,
                       const py::object& position, const py::object& quaternion_wxyz) {
             Task t;
             if (space != "pose" && space != "position")
               throw py::value_error("space: must be 'pose' or 'position', got '" + space + "'");
             t.space = space == "pose" ? TaskSpace::Pose : TaskSpace::Position;
             const int n = t.size();
             t.xdot = joint_vector(xdot, "xdot", n);
             if (py::isinstance<py::float_>(K) || py::isinstance<py::int_>(K)) {
               t.K = TaskVector::Constant(n, K.cast<double>());
             } else {
               t.K = joint_vector(K, "K", n);
             }
             for (int i = 0; i < n; ++i)
               if (!(t.K[i] > 0.0 && std::isfinite(t.K[i]))) throw py::value_error("K: every gain must be finite and > 0 [1/s]");
             if (position.is_none() != quaternion_wxyz.is_none())
               throw py::value_error("position, quaternion_wxyz: give both (the desired pose) or neither");
             if (!position.is_none()) {
               DesiredPose x;
               x.position = vector3(position, "position");
               const auto q = float_array(quaternion_wxyz, "quaternion_wxyz", {4});
               x.orientation = Eigen::Quaterniond(q.at(0), q.at(1), q.at(2), q.at(3));
               if (!(x.orientation.norm() > 0.0)) throw py::value_error("quaternion_wxyz: must not be zero");
               x.orientation.normalize();
               t.x_des = x;
             }
             return t;
           }),
           py::arg("space"), py::arg("xdot"), py::arg("K") = 5.0, py::arg("position") = py::none(),
           py::arg("quaternion_wxyz") = py::none(),
           "space 'pose' (xdot = [v; w], 6) or 'position' (xdot = v, 3) [m/s, rad/s]; K [1/s] scalar or per row; "
           "optional desired pose: position [m] and quaternion_wxyz (normalised).")
      .def_readonly("space", &Task::space)
      .def_property_readonly("xdot", [](const Task& t) { return to_array(Eigen::VectorXd(t.xdot)); })
      .def_property_readonly("K", [](const Task& t) { return to_array(Eigen::VectorXd(t.K)); })
      .def_property_readonly("size", &Task::size);
}

void bind_scenario(py::module_& m) {
  py::class_<Scenario>(m, "Scenario", "One robot state with obstacles and task (a scenario file).")
      .def_readonly("robot", &Scenario::robot)
      .def_property_readonly("q", [](const Scenario& s) { return to_array(Eigen::VectorXd(s.q)); }, "[rad]")
      .def_property_readonly("qdot", [](const Scenario& s) { return to_array(Eigen::VectorXd(s.qdot)); },
                             "q̇_nom at δ = 1 [rad/s]")
      .def_readonly("obstacles", &Scenario::obstacles, "list of Obstacle")
      .def_readonly("t_react", &Scenario::t_react, "[s]")
      .def_readonly("t_comm", &Scenario::t_comm, "[s]")
      .def_property_readonly("task", [](const Scenario& s) { return s.task ? py::cast(*s.task) : py::none(); },
                             "Task or None")
      .def("to_json", &scenario_to_json, "The scenario as self-contained JSON text (robot inline).");
}

}  // namespace

void obstacles_from(const py::handle& value, std::vector<Obstacle>& out) {
  out.clear();
  if (value.is_none()) return;
  if (py::isinstance<py::array>(value)) {
    const auto a = float_array(value, "obstacles", {-1, 3});
    for (py::ssize_t i = 0; i < a.shape(0); ++i) out.push_back(Obstacle::point(Vector3(a.at(i, 0), a.at(i, 1), a.at(i, 2))));
    return;
  }
  for (const py::handle item : value) {
    if (!py::isinstance<Obstacle>(item)) {
      throw py::type_error("obstacles: expected a sequence of pathsafe.Obstacle or a float64 array of points, shape (m, 3)");
    }
    out.push_back(item.cast<const Obstacle&>());
  }
}

void bind_model(py::module_& m) {
  bind_robot(m);
  bind_obstacle(m);
  bind_task(m);
  bind_scenario(m);
  m.def("load_robot", &robot_from, py::arg("source"), py::arg("base_dir") = py::none(),
        "A robot from a file path or a dict in the file's format (degrees); InputError names the field.");
  m.def("load_scenario", &scenario_from, py::arg("source"), py::arg("base_dir") = py::none(),
        "A scenario from a file path or a dict in the file's format; a relative robot path is resolved against the "
        "file's folder (a dict: base_dir, default the working folder). InputError names the file and field.");
}

}  // namespace pathsafe::python

// SafetyCycle from Python: the library's cycle (cycle.hpp) on a backend of the registry, set up
// by the command line's option names and checks (cycle_args.hpp), so that
//   SafetyCycle(robot, formulation="eq11", solver="glpk-simplex", capsule_rule="sound", ...)
// means exactly `pathsafe eval --formulation eq11 --solver glpk-simplex --capsule-rule sound`.
// update() converts the inputs, releases the GIL for the cycle and returns a CycleResult.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "common.hpp"
#include "cycle_args.hpp"
#include "pair_run.hpp"
#include "pathsafe/cycle.hpp"
#include "pathsafe/solvers/registry.hpp"

namespace pathsafe::python {

namespace {

/// One update's answer, with the binding row as `pathsafe eval` reports it.
struct CycleResult {
  CycleOutput out;
  std::optional<cli::Binding> binding;
};

/// The cycle and the backend it uses (the solver outlives the cycle: declared first).
class PyCycle {
 public:
  PyCycle(const Robot& robot, const cli::CycleArgs& args, double t_react, double t_comm, int max_obstacles) {
    cli::CycleChoice choice = cli::choose_cycle(args);
    solver_ = std::move(choice.selection.solver);
    choice.options.t_react = t_react;
    choice.options.t_comm = t_comm;
    choice.options.max_obstacles = max_obstacles;
    cycle_ = std::make_unique<SafetyCycle>(robot, choice.options, *solver_);  // validate(): ValueError
    args_ = args;
  }

  CycleResult update(const py::object& q, const py::object& qdot_nom, const py::object& obstacles,
                     const py::object& task, double obstacle_age, double velocity_lag) {
    const int n = cycle_->robot().dof();
    CycleInput in;
    in.q = joint_vector(q, "q", n);
    in.qdot_nom = qdot_nom.is_none() ? JointVector(JointVector::Zero(n)) : joint_vector(qdot_nom, "qdot_nom", n);
    obstacles_from(obstacles, obstacles_);
    in.obstacles = obstacles_.data();
    in.obstacle_count = static_cast<int>(obstacles_.size());
    std::optional<Task> t;
    if (!task.is_none()) t = task.cast<Task>();
    if (needs_task(cycle_->options().formulation) && !t)
      throw py::value_error("task: missing (required by formulation '" + args_.formulation + "')");
    in.task = t ? &*t : nullptr;
    in.obstacle_age = obstacle_age;
    in.velocity_lag = velocity_lag;
    CycleResult r;
    {
      py::gil_scoped_release release;
      cycle_->update(in, r.out);
    }
    r.binding = cli::binding_of(*cycle_, r.out);
    return r;
  }

  const SafetyCycle& cycle() const { return *cycle_; }
  const cli::CycleArgs& args() const { return args_; }
  std::string solver_name() const { return std::string(solver_->name()); }

 private:
  std::unique_ptr<Solver> solver_;
  std::unique_ptr<SafetyCycle> cycle_;
  cli::CycleArgs args_;
  std::vector<Obstacle> obstacles_;
};

py::object binding_dict(const std::optional<cli::Binding>& b) {
  if (!b) return py::none();
  py::dict d;
  d["link"] = b->link;
  d["obstacle"] = b->obstacle;
  d["row"] = b->row;
  d["kind"] = b->kind;
  return std::move(d);
}

void bind_status(py::module_& m) {
  py::enum_<Status> status(m, "Status", "Why an answer is what it is; every value but Optimal means a stop (δ = 0).");
  status
      .value("Optimal", Status::Optimal)
      .value("Infeasible", Status::Infeasible)
      .value("Singular", Status::Singular)
      .value("Failed", Status::Failed)
      .value("InvalidInput", Status::InvalidInput)
      .value("StaleInput", Status::StaleInput)
      .value("Unsupported", Status::Unsupported)
      .def_property_readonly("label", [](Status s) { return std::string(to_string(s)); },
                             "the command line's name: optimal, infeasible, singular, failed, ...")
      .def_property_readonly("solved", [](Status s) { return is_solved(s); });
  // Replaces enum_'s own __str__ (a def would only add an overload behind it): str() is the label.
  status.attr("__str__") = py::cpp_function([](Status s) { return std::string(to_string(s)); }, py::is_method(status));
}

void bind_result(py::module_& m) {
  py::class_<Certificate>(m, "Certificate", "What a certified exact answer proves: delta <= exact delta <= upper.")
      .def_readonly("upper", &Certificate::upper)
      .def_readonly("gap", &Certificate::gap, "(upper - delta) / upper")
      .def_readonly("evaluations", &Certificate::evaluations, "bound evaluations (or solves, criterion exact)")
      .def_readonly("budget_spent", &Certificate::budget_spent);
  py::class_<CycleResult>(m, "CycleResult", "One update's answer (the fields of `pathsafe eval --json`).")
      .def_property_readonly("status", [](const CycleResult& r) { return r.out.status; })
      .def_property_readonly("delta", [](const CycleResult& r) { return r.out.delta; }, "δ in [0, 1]; 0 on a stop")
      .def_property_readonly("qdot", [](const CycleResult& r) { return to_array(Eigen::VectorXd(r.out.qdot)); },
                             "commanded joint velocity [rad/s]; 0 on a stop")
      .def_property_readonly("binding", [](const CycleResult& r) { return binding_dict(r.binding); },
                             "{link, obstacle, row, kind} of the row that set δ, or None")
      .def_property_readonly("min_clearance", [](const CycleResult& r) { return r.out.min_clearance; },
                             "smallest link-obstacle clearance [m] (inf without obstacles)")
      .def_property_readonly("row_clearance", [](const CycleResult& r) { return r.out.row_clearance; }, "[m]")
      .def_property_readonly("max_row_violation", [](const CycleResult& r) { return r.out.max_row_violation; }, "[m²]")
      .def_property_readonly("solve_time_us", [](const CycleResult& r) { return r.out.cycle_time_us; },
                             "the whole update: kinematics, rows, solve, check [µs]")
      .def_property_readonly("reason", [](const CycleResult& r) { return std::string(r.out.reason); })
      .def_property_readonly("certificate", [](const CycleResult& r) {
            return r.out.certificate.present ? py::cast(r.out.certificate) : py::none();
          }, "Certificate of a certified exact answer, else None")
      .def("__repr__", [](const CycleResult& r) {
        return "<pathsafe.CycleResult " + std::string(to_string(r.out.status)) + " delta=" + std::to_string(r.out.delta) + ">";
      });
}

py::list backend_list() {
  py::list out;
  for (const Backend& b : backends()) out.append(std::string(b.name));
  return out;
}

py::list pair_list() {
  py::list out;
  for (const cli::Pair& p : cli::available_pairs())
    out.append(py::make_tuple(std::string(to_string(p.formulation)), std::string(p.solver)));
  return out;
}

}  // namespace

void bind_cycle(py::module_& m) {
  bind_status(m);
  bind_result(m);
  const HumanMotionOptions hm;
  py::class_<PyCycle>(m, "SafetyCycle",
                      "The per-cycle safety scaling: validated once, then update() every cycle. Options by the "
                      "command line's names (pathsafe eval --help); a bad one raises OptionError naming it.")
      .def(py::init([](const Robot& robot, const std::string& formulation, const std::string& solver,
                       const std::string& capsule_rule, const std::string& criterion, double exact_tol,
                       double t_react, double t_comm, int max_obstacles, const std::string& human_motion,
                       double human_speed, double human_acceleration, double intrusion, double sensing_uncertainty,
                       double robot_uncertainty) {
             cli::CycleArgs a;
             a.formulation = formulation;
             a.solver = solver;
             a.capsule_rule = capsule_rule;
             a.criterion = criterion;
             a.exact_tolerance = exact_tol;
             a.human_motion.model = human_motion;
             a.human_motion.values.human_speed = human_speed;
             a.human_motion.values.human_acceleration = human_acceleration;
             a.human_motion.values.intrusion = intrusion;
             a.human_motion.values.sensing_uncertainty = sensing_uncertainty;
             a.human_motion.values.robot_uncertainty = robot_uncertainty;
             return std::make_unique<PyCycle>(robot, a, t_react, t_comm, max_obstacles);
           }),
           py::arg("robot"), py::kw_only(), py::arg("formulation") = "eq14", py::arg("solver") = "closed-form",
           py::arg("capsule_rule") = "nearest", py::arg("criterion") = "rows",
           py::arg("exact_tol") = CertifiedExactOptions{}.tolerance, py::arg("t_react") = 0.0, py::arg("t_comm") = 0.0,
           py::arg("max_obstacles") = 64, py::arg("human_motion") = "none", py::arg("human_speed") = hm.human_speed,
           py::arg("human_acceleration") = hm.human_acceleration, py::arg("intrusion") = hm.intrusion,
           py::arg("sensing_uncertainty") = hm.sensing_uncertainty, py::arg("robot_uncertainty") = hm.robot_uncertainty)
      .def("update", &PyCycle::update, py::arg("q"), py::arg("qdot_nom") = py::none(), py::arg("obstacles") = py::tuple(),
           py::arg("task") = py::none(), py::arg("obstacle_age") = 0.0, py::arg("velocity_lag") = 0.0,
           "One cycle: q [rad] and q̇_nom [rad/s] as float64 arrays of shape (dof,), obstacles (a list of Obstacle "
           "or points (m, 3) [m]), the Task for eq11/eq12; returns a CycleResult. Never raises for a hard state: a "
           "stop has its status and reason.")
      .def_property_readonly("robot", [](const PyCycle& c) { return c.cycle().robot(); })
      .def_property_readonly("formulation", [](const PyCycle& c) { return std::string(to_string(c.cycle().options().formulation)); })
      .def_property_readonly("solver", &PyCycle::solver_name)
      .def_property_readonly("capsule_rule", [](const PyCycle& c) { return c.args().capsule_rule; })
      .def_property_readonly("criterion", [](const PyCycle& c) { return c.args().criterion; })
      .def("rows", [](const PyCycle& c) { return rows_dict(c.cycle().kinematics(), c.cycle().rows()); },
           "The rows of the last update (grown by human motion where it applies), as Robot.constraint_rows().");
  m.def("backends", &backend_list, "The solver backends of this build, by their command-line names.");
  m.def("available_pairs", &pair_list, "The (formulation, solver) pairs of this build, as `pathsafe compare` lists them.");
  m.def("formulations", [] {
    py::list out;
    for (std::string_view f : cli::formulation_names()) out.append(std::string(f));
    return out;
  }, "eq11, eq12, eq14, exact");
  m.def("supports", [](const std::string& formulation, const std::string& solver, const std::string& capsule_rule) {
    try {
      (void)cli::select(formulation, solver, capsule_rule);
      return true;
    } catch (const cli::UsageError&) {
      return false;
    }
  }, py::arg("formulation"), py::arg("solver"), py::arg("capsule_rule") = "nearest",
  "Whether this build's solver takes the formulation under the capsule rule.");
}

}  // namespace pathsafe::python

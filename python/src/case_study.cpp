// The case study of section IV (pathsafe::sim) and the benchmark's recorded states
// (benchmarks/states.hpp) from Python. The laws are the command line's (case_study_laws.hpp):
// a name means the same law as `pathsafe case-study --law NAME`, and a summary row has the
// fields of its summary.json. Histories are NumPy arrays, or pandas DataFrames when pandas is
// importable (dataframe=None) or asked for (dataframe=True). Built only with pathsafe::sim.

#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "pathsafe/config.hpp"

#if PATHSAFE_HAS_CERES

#include "case_study_laws.hpp"
#include "common.hpp"
#include "cycle_args.hpp"
#include "pathsafe/io.hpp"
#include "pathsafe/pc/skeleton.hpp"
#include "pathsafe/sim/case_study.hpp"
#include "pathsafe/sim/case_study_path.hpp"
#include "pathsafe/sim/operator.hpp"

#if PATHSAFE_PYTHON_HAS_STATES
#include "states.hpp"
#endif

namespace pathsafe::python {

namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

bool use_pandas(const py::object& dataframe) {
  if (!dataframe.is_none()) return dataframe.cast<bool>();
  try {
    py::module_::import("pandas");
    return true;
  } catch (const py::error_already_set&) {
    return false;
  }
}

py::object json_to_python(const nlohmann::ordered_json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

// One law's history: the columns of the command line's <law>.csv, plus the two margins.
py::object history_table(const std::vector<sim::CaseStudySample>& h, int dof, bool pandas) {
  const std::vector<std::string> scalar = {"t", "tau", "delta_computed", "delta_applied", "min_clearance",
                                           "criterion_margin", "iso_margin", "tcp_x", "tcp_y", "tcp_z"};
  const Eigen::Index k = static_cast<Eigen::Index>(h.size());
  RowMatrix cols(static_cast<Eigen::Index>(scalar.size()) + dof, k);
  for (Eigen::Index i = 0; i < k; ++i) {
    const sim::CaseStudySample& s = h[static_cast<size_t>(i)];
    const double v[] = {s.t, s.tau, s.delta_computed, s.delta_applied, s.min_clearance, s.criterion_margin,
                        s.iso_margin, s.tcp.x(), s.tcp.y(), s.tcp.z()};
    for (size_t c = 0; c < scalar.size(); ++c) cols(static_cast<Eigen::Index>(c), i) = v[c];
    for (int j = 0; j < dof; ++j) cols(static_cast<Eigen::Index>(scalar.size()) + j, i) = s.q[j];
  }
  py::dict d;
  for (size_t c = 0; c < scalar.size(); ++c) d[py::str(scalar[c])] = to_array(Eigen::VectorXd(cols.row(static_cast<Eigen::Index>(c))));
  for (int j = 0; j < dof; ++j)
    d[py::str("q" + std::to_string(j + 1))] = to_array(Eigen::VectorXd(cols.row(static_cast<Eigen::Index>(scalar.size()) + j)));
  if (!pandas) return std::move(d);
  return py::module_::import("pandas").attr("DataFrame")(d);
}

struct CaseStudyArgs {
  std::vector<std::string> laws;
  std::string path_file, operator_file;
  sim::CaseStudyOptions sim;
};

// The run itself, without the GIL: the path's inverse kinematics, then every law in the loop.
struct CaseStudyRun {
  std::vector<cli::LawInstance> laws;
  std::vector<sim::CaseStudySummary> summaries;
  std::vector<std::vector<sim::CaseStudySample>> histories;
  double nominal_time = 0.0;
  int dof = 0;
};

CaseStudyRun run(const CaseStudyArgs& a) {
  CaseStudyRun r;
  std::vector<cli::LawSpec> specs;
  for (const std::string& n : a.laws) specs.push_back(cli::standard_spec(n));
  const sim::CaseStudyPath cs = sim::load_case_study_path(a.path_file);
  const sim::CellLayout cell;
  const pc::BodyModel body = pc::default_body();
  const pc::SkeletonTrajectory person = a.operator_file.empty()
                                            ? sim::animate(sim::OperatorParameters{}, cell, sim::scripted_operator_keys(cell))
                                            : pc::load_skeleton_csv(a.operator_file);
  const sim::JointPath path = sim::make_joint_path(cs);
  r.dof = path.robot().dof();
  for (const cli::LawSpec& s : specs) r.laws.push_back(cli::make_law(s, path.robot(), a.sim, body.size()));
  r.nominal_time = cli::nominal_completion_time(path, body, a.sim);
  for (cli::LawInstance& li : r.laws) {
    std::vector<sim::CaseStudySample> history;
    sim::CaseStudySummary s = sim::simulate(path, &person, body, *li.law, a.sim, a.sim.record_history ? &history : nullptr);
    s.productivity = r.nominal_time / s.completion_time_s;
    r.summaries.push_back(s);
    r.histories.push_back(std::move(history));
  }
  return r;
}

py::dict run_case_study(const py::object& laws, const std::string& path_file, const std::string& operator_file,
                        double t_comm, double t_react, double resume_distance, double lookahead, double human_speed,
                        double human_acceleration, double intrusion, double sensing_uncertainty,
                        double robot_uncertainty, bool history, const py::object& dataframe) {
  CaseStudyArgs a;
  if (laws.is_none()) {
    a.laws = cli::standard_law_names();
  } else if (py::isinstance<py::str>(laws)) {
    a.laws = {laws.cast<std::string>()};
  } else {
    a.laws = laws.cast<std::vector<std::string>>();
  }
  a.path_file = path_file;
  a.operator_file = operator_file;
  a.sim.t_comm = t_comm;
  a.sim.t_react = t_react;
  a.sim.resume_distance = resume_distance;
  a.sim.lookahead = lookahead;
  cli::HumanMotionArgs hm;  // the model is each law's own (the -iso laws); these are its terms
  hm.values.human_speed = human_speed;
  hm.values.human_acceleration = human_acceleration;
  hm.values.intrusion = intrusion;
  hm.values.sensing_uncertainty = sensing_uncertainty;
  hm.values.robot_uncertainty = robot_uncertainty;
  a.sim.human_motion = cli::human_motion_options(hm);
  a.sim.record_history = history;
  const bool pandas = use_pandas(dataframe);

  CaseStudyRun r;
  {
    py::gil_scoped_release release;
    r = run(a);
  }
  py::list rows;
  py::dict histories;
  for (size_t i = 0; i < r.laws.size(); ++i) {
    rows.append(json_to_python(cli::summary_json(r.laws[i].spec, r.summaries[i])));
    if (history) histories[py::str(r.summaries[i].law)] = history_table(r.histories[i], r.dof, pandas);
  }
  py::dict out;
  out["summary"] = pandas ? py::module_::import("pandas").attr("DataFrame")(rows) : py::object(rows);
  out["histories"] = histories;
  out["nominal_time_s"] = r.nominal_time;
  return out;
}

#if PATHSAFE_PYTHON_HAS_STATES
py::dict states_dict(const bench::StateSequence& seq) {
  const int k = static_cast<int>(seq.states.size());
  const int n = seq.robot.dof();
  RowMatrix q(k, n), qdot(k, n);
  Eigen::VectorXd t(k);
  py::list obstacles, pose_tasks, position_tasks;
  for (int i = 0; i < k; ++i) {
    const bench::State& s = seq.states[static_cast<size_t>(i)];
    t[i] = s.t;
    q.row(i) = s.q.transpose();
    qdot.row(i) = s.qdot_nom.transpose();
    obstacles.append(py::cast(s.obstacles));
    pose_tasks.append(py::cast(s.pose_task));
    position_tasks.append(py::cast(s.position_task));
  }
  py::dict d;
  d["robot_label"] = seq.robot_label;
  d["robot"] = py::cast(seq.robot);
  d["t"] = to_array(t);
  d["q"] = matrix_array(q);
  d["qdot_nom"] = matrix_array(qdot);
  d["obstacles"] = obstacles;
  d["pose_task"] = pose_tasks;
  d["position_task"] = position_tasks;
  return d;
}

py::dict benchmark_states(const std::string& robot, int count, int capsules, const std::string& data_dir) {
  if (count < 1 || count > 100000) throw py::value_error("count: must be in 1..100000, got " + std::to_string(count));
  if (capsules < 1 || capsules > 4096) throw py::value_error("capsules: must be in 1..4096, got " + std::to_string(capsules));
  const bool chain = robot.rfind("chain", 0) == 0;
  if (robot != "irb140" && robot != "iiwa14" && !chain)
    throw py::value_error("robot: must be irb140, iiwa14 or chainN (N joints), got '" + robot + "'");
  int joints = 0;
  if (chain) {
    try {
      joints = std::stoi(robot.substr(5));
    } catch (const std::exception&) {
      joints = 0;
    }
    if (joints < 2 || joints > kMaxJoints)
      throw py::value_error("robot: chainN needs N in 2.." + std::to_string(kMaxJoints) + ", got '" + robot + "'");
  }
  bench::StateSequence seq;
  {
    py::gil_scoped_release release;
    bench::SequenceOptions so;
    so.data_dir = data_dir;
    so.count = count;
    seq = bench::case_study_sequence(so);
    if (robot == "iiwa14") seq = bench::moving_robot_sequence(seq, load_robot(data_dir + "/robots/kuka_iiwa14.json"), "iiwa14");
    if (chain) seq = bench::moving_robot_sequence(seq, bench::synthetic_chain(joints), robot);
    if (capsules != bench::kOperatorCapsules) seq = bench::crowd_sequence(seq, capsules, count);
  }
  return states_dict(seq);
}
#endif

}  // namespace

void bind_case_study(py::module_& m) {
  const sim::CaseStudyOptions o;
  const HumanMotionOptions hm;
  py::list names;
  for (const std::string& n : cli::standard_law_names()) names.append(n);
  m.attr("CASE_STUDY_LAWS") = names;
  m.def("run_case_study", &run_case_study, py::kw_only(), py::arg("laws") = py::none(),
        py::arg("path_file") = std::string(PATHSAFE_PYTHON_DATA_DIR) + "/case_study/path.json",
        py::arg("operator_file") = "", py::arg("t_comm") = o.t_comm, py::arg("t_react") = o.t_react,
        py::arg("resume_distance") = o.resume_distance, py::arg("lookahead") = o.lookahead,
        py::arg("human_speed") = hm.human_speed, py::arg("human_acceleration") = hm.human_acceleration,
        py::arg("intrusion") = hm.intrusion,
        py::arg("sensing_uncertainty") = hm.sensing_uncertainty, py::arg("robot_uncertainty") = hm.robot_uncertainty,
        py::arg("history") = true, py::arg("dataframe") = py::none(),
        "The case study of section IV for the given laws (names of `pathsafe case-study --law`; default all), "
        "with the scripted operator (or a skeleton CSV); human_speed .. robot_uncertainty are the -iso laws' terms and C + Z_d + Z_r of the ISO check (--human-speed, ...). Returns {'summary': rows as in summary.json (a DataFrame "
        "with pandas), 'histories': {law: columns t, tau, delta_computed, delta_applied, min_clearance, "
        "criterion_margin, iso_margin, tcp_x..z, q1..qn}, 'nominal_time_s'}. Releases the GIL; takes seconds to "
        "minutes (inverse kinematics of the path, then every law).");
#if PATHSAFE_PYTHON_HAS_STATES
  m.def("benchmark_states", &benchmark_states, py::kw_only(), py::arg("robot") = "irb140", py::arg("count") = 500,
        py::arg("capsules") = bench::kOperatorCapsules, py::arg("data_dir") = std::string(PATHSAFE_PYTHON_DATA_DIR),
        "The benchmark's recorded cycle inputs (benchmarks/states.hpp): consecutive 4 ms states of irb140 (the case "
        "study), iiwa14 or chainN with the operator's capsules (or a crowd of `capsules`). Returns a dict: "
        "robot_label, robot, t (k,), q and qdot_nom (k, dof), obstacles, pose_task, position_task (lists of k).");
#endif
}

}  // namespace pathsafe::python

#else  // without pathsafe::sim: the functions exist and say why they cannot run

namespace pathsafe::python {

void bind_case_study(py::module_& m) {
  m.attr("CASE_STUDY_LAWS") = py::list();
  m.def("run_case_study", [](const py::args&, const py::kwargs&) {
    throw py::value_error("run_case_study: not in this build (pathsafe::sim needs Ceres; PATHSAFE_WITH_CERES=ON)");
  });
}

}  // namespace pathsafe::python

#endif

// pathsafe-microbench: Google Benchmark timings of the cycle's kernels on
// consecutive case-study states (states.hpp): kinematics with Jacobians, segment distances,
// row assembly, and the solves alone — closed form (eq. 15), the native LP (eq. 11) and GLPK's
// warm-started simplex — each on problems built exactly as SafetyCycle builds them.
// Each iteration moves to the next 4 ms state, so warm starts see the loop's sequence.
//
//   pathsafe-microbench [--benchmark_filter=REGEX] [Google Benchmark flags]
// The data folder is compiled in (PATHSAFE_BENCH_DATA_DIR) or given as PATHSAFE_DATA_DIR.

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "pathsafe/constraints.hpp"
#include "pathsafe/geometry.hpp"
#include "pathsafe/io.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/solver.hpp"
#include "pathsafe/solvers/registry.hpp"
#include "pathsafe/task.hpp"
#include "problems.hpp"
#include "states.hpp"

#ifndef PATHSAFE_BENCH_DATA_DIR
#define PATHSAFE_BENCH_DATA_DIR "data"
#endif

namespace pathsafe::bench {
namespace {

constexpr int kStates = 200;

std::string data_dir() {
  const char* env = std::getenv("PATHSAFE_DATA_DIR");
  return env != nullptr && *env != '\0' ? env : PATHSAFE_BENCH_DATA_DIR;
}

// The sequences, generated once for the whole executable.
struct Sequences {
  StateSequence irb140, iiwa, chain48, crowd256;
  Sequences() {
    SequenceOptions so;
    so.data_dir = data_dir();
    so.count = kStates;
    irb140 = case_study_sequence(so);
    iiwa = moving_robot_sequence(irb140, load_robot(so.data_dir + "/robots/kuka_iiwa14.json"), "iiwa14");
    chain48 = moving_robot_sequence(irb140, synthetic_chain(48), "chain48");
    crowd256 = crowd_sequence(irb140, 256, kStates);
  }
};
const Sequences& sequences() {
  static const Sequences s;
  return s;
}

const StateSequence& robot_arg(int index) {
  const Sequences& s = sequences();
  return index == 0 ? s.irb140 : index == 1 ? s.iiwa : s.chain48;
}

// --- kernels -------------------------------------------------------------------------

void BM_KinematicsWithJacobian(benchmark::State& st) {  // FK + 6×n task Jacobian + J_P q̇_nom
  const StateSequence& seq = robot_arg(static_cast<int>(st.range(0)));
  Kinematics kin;
  TaskJacobian J;
  PointVelocities v{};
  size_t k = 0;
  for (auto _ : st) {
    const State& s = seq.states[k++ % seq.states.size()];
    forward_kinematics(seq.robot, s.q, kin);
    task_jacobian(kin, false, J);
    point_velocities(kin, s.qdot_nom, v);
    benchmark::DoNotOptimize(J.data());
    benchmark::DoNotOptimize(v.data());
  }
  st.SetLabel(seq.robot_label);
}
BENCHMARK(BM_KinematicsWithJacobian)->Arg(0)->Arg(1)->Arg(2);

void BM_SegmentDistance(benchmark::State& st) {  // Ericson §5.1.9, link segment vs capsule axis
  const StateSequence& seq = sequences().irb140;
  std::vector<Kinematics> kin(seq.states.size());
  for (size_t k = 0; k < kin.size(); ++k) forward_kinematics(seq.robot, seq.states[k].q, kin[k]);
  size_t k = 0;
  for (auto _ : st) {
    const size_t i = k++ % kin.size();
    const Obstacle& o = seq.states[i].obstacles[i % kOperatorCapsules];
    const int link = 1 + static_cast<int>(i % static_cast<size_t>(kin[i].link_count()));
    benchmark::DoNotOptimize(closest_points_segments(kin[i].point[link - 1], kin[i].point[link], o.c0, o.c1));
  }
}
BENCHMARK(BM_SegmentDistance);

void BM_AssembleRows(benchmark::State& st) {  // eqs. 8–9 for every link × capsule
  const int capsules = static_cast<int>(st.range(0));
  const StateSequence& seq = sequences().crowd256;
  const BrakingTimes tb = braking_times(seq.robot, 0.0, 0.0);
  std::vector<Kinematics> kin(seq.states.size());
  for (size_t k = 0; k < kin.size(); ++k) forward_kinematics(seq.robot, seq.states[k].q, kin[k]);
  ConstraintSet rows(rows_needed(seq.robot.link_count(), capsules, CapsuleRule::Nearest));
  size_t k = 0;
  for (auto _ : st) {
    const size_t i = k++ % kin.size();
    assemble_rows(kin[i], tb, seq.states[i].obstacles.data(), capsules, CapsuleRule::Nearest, rows);
    benchmark::DoNotOptimize(rows.clearance);
  }
  st.counters["rows"] = rows.size();
}
BENCHMARK(BM_AssembleRows)->Arg(1)->Arg(15)->Arg(64)->Arg(256);

// A backend's solve alone, on prepared problems of consecutive states.
void solve_only(benchmark::State& st, const char* solver_name, Formulation f, const StateSequence& seq, TaskSpace space) {
  const std::unique_ptr<Solver> solver = make_solver(solver_name);
  if (!solver || !solver->supports(f, CapsuleRule::Nearest)) {
    st.SkipWithError("backend not built or formulation unsupported");
    return;
  }
  const std::unique_ptr<PreparedSet> set = prepare_problems(seq, seq.capsules(), f, space);
  solver->prepare(set->robot, set->max_rows);
  Solution sol;
  sol.qdot = JointVector::Zero(set->robot.dof());
  int optimal = 0;
  size_t k = 0;
  for (auto _ : st) {
    solver->solve(set->items[k++ % set->items.size()]->problem, sol);
    optimal += sol.status == Status::Optimal ? 1 : 0;
    benchmark::DoNotOptimize(sol.delta);
  }
  st.counters["optimal"] = benchmark::Counter(optimal, benchmark::Counter::kAvgIterations);
  st.SetLabel(seq.robot_label + (!needs_task(f) ? "" : space == TaskSpace::Pose ? " pose" : " position"));
}

void BM_ClosedFormEq14(benchmark::State& st) { solve_only(st, "closed-form", Formulation::Eq14, sequences().irb140, TaskSpace::Pose); }
BENCHMARK(BM_ClosedFormEq14);
void BM_ClosedFormEq12(benchmark::State& st) { solve_only(st, "closed-form", Formulation::Eq12, sequences().irb140, TaskSpace::Pose); }
BENCHMARK(BM_ClosedFormEq12);
void BM_NativeEq11(benchmark::State& st) {
  const int which = static_cast<int>(st.range(0));
  solve_only(st, "native", Formulation::Eq11, which == 1 ? sequences().iiwa : sequences().irb140,
             which == 2 ? TaskSpace::Position : TaskSpace::Pose);
}
BENCHMARK(BM_NativeEq11)->Arg(0)->Arg(1)->Arg(2);
void BM_GlpkSimplexEq11(benchmark::State& st) {
  const int which = static_cast<int>(st.range(0));
  solve_only(st, "glpk-simplex", Formulation::Eq11, which == 1 ? sequences().iiwa : sequences().irb140,
             which == 2 ? TaskSpace::Position : TaskSpace::Pose);
}
BENCHMARK(BM_GlpkSimplexEq11)->Arg(0)->Arg(1)->Arg(2);
void BM_GlpkSimplexEq14(benchmark::State& st) { solve_only(st, "glpk-simplex", Formulation::Eq14, sequences().irb140, TaskSpace::Pose); }
BENCHMARK(BM_GlpkSimplexEq14);

}  // namespace
}  // namespace pathsafe::bench

BENCHMARK_MAIN();

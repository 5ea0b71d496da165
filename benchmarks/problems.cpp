#include "problems.hpp"

#include <algorithm>

#include "pathsafe/constraints.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/task.hpp"

namespace pathsafe::bench {

std::unique_ptr<PreparedSet> prepare_problems(const StateSequence& seq, int capsules, Formulation f, TaskSpace space) {
  auto owner = std::make_unique<PreparedSet>();
  PreparedSet& set = *owner;
  set.robot = seq.robot;
  set.braking_times = braking_times(seq.robot, 0.0, 0.0);
  set.max_rows = rows_needed(seq.robot.link_count(), capsules, CapsuleRule::Nearest);
  set.items.reserve(seq.states.size());
  for (const State& s : seq.states) {
    auto p = std::make_unique<PreparedProblem>();
    p->rows.reserve(set.max_rows);
    refresh_problem(set, s, capsules, space, *p);
    Problem& pr = p->problem;
    pr.formulation = f;
    pr.capsule_rule = CapsuleRule::Nearest;
    pr.robot = &set.robot;
    pr.kin = &p->kin;
    pr.braking_times = &set.braking_times;
    pr.rows = &p->rows;
    pr.obstacles = ObstacleView(s.obstacles.data(), std::min<int>(capsules, static_cast<int>(s.obstacles.size())));
    if (needs_task(f)) {
      pr.J = &p->J;
      pr.xdot = &p->xdot;
      pr.feedback = &p->feedback;
    } else {
      pr.qdot_nom = &p->qdot_nom;
      pr.v_nom = &p->v_nom;
    }
    set.items.push_back(std::move(p));
  }
  return owner;
}

void refresh_problem(const PreparedSet& set, const State& s, int capsules, TaskSpace space, PreparedProblem& p) {
  const int m = std::min<int>(capsules, static_cast<int>(s.obstacles.size()));
  forward_kinematics(set.robot, s.q, p.kin);
  assemble_rows(p.kin, set.braking_times, s.obstacles.data(), m, CapsuleRule::Nearest, p.rows);
  p.qdot_nom = s.qdot_nom;
  point_velocities(p.kin, p.qdot_nom, p.v_nom);
  const Task& task = space == TaskSpace::Pose ? s.pose_task : s.position_task;
  task_jacobian(p.kin, task.position_only(), p.J);
  p.xdot = task.xdot;
  p.feedback = task.K.cwiseProduct(task_error(task, p.kin));
}

}  // namespace pathsafe::bench

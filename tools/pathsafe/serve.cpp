// `pathsafe serve`: the external PC of Figs. 5–6 over real sockets (docs/bridge.md). Listens
// for the robot controller on TCP, takes joint states and skeleton frames on UDP (or replays
// a skeleton CSV), runs the 4 ms cycle with any formulation × solver and streams
// `SPEED <p> <seq>` at the message rate. The loop is pathsafe::bridge::Server.

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "common.hpp"
#include "pathsafe/config.hpp"

#if PATHSAFE_HAS_BRIDGE

#include <atomic>
#include <csignal>
#include <fstream>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <system_error>

#include "pathsafe/bridge/server.hpp"
#include "pathsafe/io.hpp"
#include "pathsafe/pc/skeleton.hpp"
#include "registry.hpp"

#endif

#if PATHSAFE_HAS_BRIDGE && PATHSAFE_HAS_CERES
#include <memory>

#include "pathsafe/sim/case_study_path.hpp"
#endif

namespace pathsafe::cli {

CLI::App* add_serve_command(CLI::App& app, ServeOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "serve", "Run the external-PC bridge: SPEED to the controller over TCP, joint states and skeletons over UDP.");
  cmd->add_option("--robot", o.robot, "robot file (JSON, data/README.md)")->capture_default_str();
  cmd->add_option("--formulation", o.formulation, "eq11 | eq12 | eq14 | exact")->capture_default_str();
  cmd->add_option("--solver", o.solver, "closed-form | glpk-simplex | glpk-interior | ipopt | nlopt | native")
      ->capture_default_str();
  cmd->add_option("--capsule-rule", o.capsule_rule, "nearest | sound (docs/formulations.md)")->capture_default_str();
  cmd->add_option("--address", o.address, "IPv4 address every socket binds to (loopback by default)")
      ->capture_default_str();
  cmd->add_option("--port", o.port, "TCP port the controller connects to")->capture_default_str()->check(CLI::Range(0, 65535));
  cmd->add_option("--joint-port", o.joint_port, "UDP port of JOINTS datagrams")->capture_default_str()->check(CLI::Range(0, 65535));
  cmd->add_option("--skeleton-port", o.skeleton_port, "UDP port of SKELETON datagrams")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  cmd->add_option("--replay", o.replay, "skeleton CSV (skeleton.hpp) replayed instead of the skeleton feed; "
                                        "its t = 0 is the first accepted joint state");
  cmd->add_option("--path", o.path, "the programmed path (case-study path JSON): with it, and joint states that carry "
                                    "'T tau', each cycle also checks the states the robot may reach before its SPEED "
                                    "takes effect (look-ahead)");
  cmd->add_option("--lookahead", o.lookahead, "look-ahead horizon [s]; negative: t-comm + 2/rate; 0: none")
      ->capture_default_str();
  cmd->add_option("--rate", o.rate, "SPEED messages per second [Hz]")->capture_default_str();
  cmd->add_option("--cycle", o.cycle, "PC cycle [s]")->capture_default_str();
  cmd->add_option("--max-joint-age", o.max_joint_age, "older joint state -> 0 % [s]")->capture_default_str();
  cmd->add_option("--max-skeleton-age", o.max_skeleton_age, "older skeleton -> 0 % [s]")->capture_default_str();
  cmd->add_option("--t-react", o.t_react, "reaction allowance added to the braking time [s]")->capture_default_str();
  cmd->add_option("--t-comm", o.t_comm, "communication allowance added to the braking time [s]")->capture_default_str();
  cmd->add_option("--resume-distance", o.resume_distance, "hysteresis: resume once the minimum clearance >= this [m]")
      ->capture_default_str();
  cmd->add_option("--workspace-radius", o.workspace_radius, "skeleton coordinates beyond this are rejected [m]")
      ->capture_default_str();
  cmd->add_option("--duration", o.duration, "stop after this long [s]; 0: until SIGINT/SIGTERM")->capture_default_str();
  cmd->add_option("--log", o.log, "log file (every message sent, every input rejected); default stdout");
  add_human_motion_options(cmd, o.human_motion);
  cmd->footer(
      "Wire formats (docs/bridge.md):\n"
      "  to the controller (TCP)  SPEED <p> <seq>\\n        p = floor(100 delta) in [0, 100]\n"
      "  joints (UDP)             JOINTS <seq> <n> q_1..q_n qdot_1..qdot_n [T tau]   [rad, rad/s, s]\n"
      "  skeleton (UDP)           SKELETON <seq> <m> x y z x15 xm            [m], m = 0: nobody\n"
      "Fail-safe: no input since start, stale input, or a stop status -> 0 %. Research software, not a safety function.\n"
      "Exit: 0 after --duration or a signal; 2 bad input, bad option or a port that cannot be bound.\n");
  return cmd;
}

#if PATHSAFE_HAS_BRIDGE

namespace {

// Set by SIGINT / SIGTERM (a lock-free atomic may be stored from a signal handler).
std::atomic<bool> serve_stop{false};
extern "C" void serve_on_signal(int) { serve_stop.store(true); }

// The programmed path, solved by inverse kinematics (pathsafe::sim); its robot must be --robot's.
std::unique_ptr<const pc::PathPreview> load_path(const std::string& file, const Robot& robot) {
#if PATHSAFE_HAS_CERES
  const sim::CaseStudyPath cs = sim::load_case_study_path(file);
  if (cs.robot.dof() != robot.dof()) throw InputError(file, "robot", "the path's robot has another joint count than --robot");
  return std::make_unique<sim::JointPath>(sim::make_joint_path(cs));
#else
  (void)robot;
  throw UsageError("serve --path " + file + ": this build has no pathsafe::sim (Ceres) to solve the path");
#endif
}

}  // namespace

int run_serve(const ServeOptions& o) {
  Selection sel = select(o.formulation, o.solver, o.capsule_rule);
  const HumanMotionOptions human_motion = human_motion_options(o.human_motion);
  const Robot robot = load_robot(o.robot);
  std::optional<pc::SkeletonTrajectory> replay;
  if (!o.replay.empty()) replay = pc::load_skeleton_csv(o.replay);

  std::unique_ptr<const pc::PathPreview> path;
  if (!o.path.empty()) path = load_path(o.path, robot);

  std::ofstream log_file;
  if (!o.log.empty()) {
    log_file.open(o.log);
    if (!log_file) throw InputError(o.log, "file", "cannot write the log");
  }
  std::ostream& log = o.log.empty() ? std::cout : log_file;

  CycleOptions cycle;
  cycle.formulation = sel.formulation;
  cycle.capsule_rule = sel.capsule_rule;
  cycle.t_react = o.t_react;
  cycle.t_comm = o.t_comm;
  cycle.human_motion = human_motion;
  bridge::ServerOptions options;
  options.address = o.address;
  options.controller_port = o.port;
  options.joint_port = o.joint_port;
  options.skeleton_port = o.skeleton_port;
  options.cycle_s = o.cycle;
  options.message_rate_hz = o.rate;
  options.max_joint_age_s = o.max_joint_age;
  options.max_skeleton_age_s = o.max_skeleton_age;
  options.resume_distance = o.resume_distance;
  options.workspace_radius = o.workspace_radius;
  options.duration_s = o.duration;
  options.lookahead_s = o.lookahead;

  std::optional<bridge::Server> server;
  try {
    server.emplace(robot, cycle, *sel.solver, options, &log, replay ? &*replay : nullptr, path.get());
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("serve: ") + e.what());
  } catch (const std::system_error& e) {
    throw UsageError(std::string("serve: ") + e.what());
  }
  std::signal(SIGINT, serve_on_signal);
  std::signal(SIGTERM, serve_on_signal);
  server->run(serve_stop);

  const bridge::ServerStats s = server->stats();
  log << "summary: cycles " << s.cycles << ", late " << s.late_cycles << ", max lateness " << s.max_lateness_us
      << " us, max cycle " << s.max_cycle_us << " us, look-ahead cycles " << s.lookahead_cycles << ", sent " << s.messages_sent << ", unsent " << s.messages_unsent
      << ", connections " << s.connections << ", joint accepted " << s.joint_accepted << " rejected "
      << s.joint_rejected_total() << ", skeleton accepted " << s.skeleton_accepted << " rejected "
      << s.skeleton_rejected_total() << std::endl;
  return kExitOk;
}

#else

int run_serve(const ServeOptions&) {
  throw UsageError("serve: this build has no pathsafe::bridge (it needs pathsafe::sim, i.e. Ceres, and POSIX sockets)");
}

#endif

}  // namespace pathsafe::cli

// Robots in the URDF form (docs/conventions.md, "URDF robots"): the shipped IRB 140 URDF
// against the manufacturer DH file (same chain points, Jacobians, rows and δ), the shipped iiwa
// URDF against its DH file (same flange frame and task Jacobian), a general chain with
// prismatic, continuous and fixed joints against an independent URDF forward kinematics and
// finite differences, and bad URDFs and sidecars.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "pathsafe/cycle.hpp"
#include "pathsafe/io.hpp"
#include "pathsafe/kinematics.hpp"
#include "support/backends.hpp"
#include "support/process.hpp"
#include "support/randomizer.hpp"
#include "support/urdf_writer.hpp"

namespace pathsafe {
namespace {

namespace fs = std::filesystem;
using test::Randomizer;

// The issue's tolerance for "the same"; both forms agree to ~1e-15 in practice.
constexpr double kSame = 1e-9;
// Central differences with h = 1e-6 on O(1) geometry: truncation ~1e-12, rounding ~1e-10.
constexpr double kFiniteDifference = 1e-7;

std::string robot_file(const std::string& name) { return test::source_dir() + "/data/robots/" + name; }

JointVector random_q(Randomizer& rnd, const Robot& robot) {
  JointVector q(robot.dof());
  for (int i = 0; i < robot.dof(); ++i) {
    const DhJoint& j = robot.joints[static_cast<size_t>(i)];
    q[i] = rnd.uniform(j.q_min.value_or(-3.0), j.q_max.value_or(3.0));
  }
  return q;
}

void expect_near(const Vector3& a, const Vector3& b, double tol, const std::string& what) {
  EXPECT_LE((a - b).norm(), tol) << what << ": " << a.transpose() << " vs " << b.transpose();
}

/// Both robots at q: the same flange (TCP) frame and task Jacobian; returns both kinematics.
std::pair<Kinematics, Kinematics> expect_same_flange_and_jacobian(const Robot& urdf, const Robot& dh, const JointVector& q) {
  Kinematics ku, kd;
  forward_kinematics(urdf, q, ku);
  forward_kinematics(dh, q, kd);
  expect_near(ku.tcp(), kd.tcp(), kSame, "flange");
  EXPECT_LE((ku.tcp_rotation - kd.tcp_rotation).norm(), kSame);
  TaskJacobian Ju, Jd;
  task_jacobian(ku, false, Ju);
  task_jacobian(kd, false, Jd);
  EXPECT_LE((Ju - Jd).norm(), kSame);
  return {ku, kd};
}

// ------------------------------------------------------------------ the shipped robots

TEST(UrdfRobot, Irb140HasTheManufacturerJointData) {
  const Robot urdf = load_robot(robot_file("abb_irb140_urdf.json"));
  const Robot dh = load_robot(robot_file("abb_irb140_manufacturer.json"));
  ASSERT_TRUE(urdf.chain.has_value());
  EXPECT_EQ(urdf.chain->base, "base_link");
  EXPECT_EQ(urdf.chain->tip, "tool0");
  EXPECT_TRUE(fs::path(urdf.chain->urdf).is_absolute());
  ASSERT_EQ(urdf.dof(), dh.dof());
  EXPECT_EQ(urdf.has_tool(), dh.has_tool());
  for (int i = 0; i < dh.dof(); ++i) {
    const DhJoint& u = urdf.joints[static_cast<size_t>(i)];
    const DhJoint& d = dh.joints[static_cast<size_t>(i)];
    EXPECT_FALSE(u.prismatic);
    EXPECT_EQ(u.braking_time, d.braking_time) << "joint " << i;
    ASSERT_TRUE(u.qdot_max && u.q_min && u.q_max) << "joint " << i;
    EXPECT_NEAR(*u.qdot_max, *d.qdot_max, 1e-15) << "joint " << i;
    EXPECT_NEAR(*u.q_min, *d.q_min, 1e-15) << "joint " << i;
    EXPECT_NEAR(*u.q_max, *d.q_max, 1e-15) << "joint " << i;
  }
}

TEST(UrdfRobot, Irb140ChainAndJacobiansEqualTheManufacturerDh) {
  const Robot urdf = load_robot(robot_file("abb_irb140_urdf.json"));
  const Robot dh = load_robot(robot_file("abb_irb140_manufacturer.json"));
  for (int c = 0; c < test::test_count(200); ++c) {
    Randomizer rnd("UrdfRobot.Irb140Chain", static_cast<std::uint64_t>(c));
    SCOPED_TRACE(rnd.context());
    const auto [ku, kd] = expect_same_flange_and_jacobian(urdf, dh, random_q(rnd, dh));
    ASSERT_EQ(ku.point_count(), kd.point_count());
    for (int k = 0; k < kd.point_count(); ++k) expect_near(ku.point[k], kd.point[k], kSame, "P_" + std::to_string(k));
    for (int j = 0; j < kd.dof; ++j) expect_near(ku.z[j], kd.z[j], kSame, "z_" + std::to_string(j));
    const int link = rnd.integer(1, kd.link_count());
    const Vector3 p = kd.point[link - 1] + rnd.uniform(0.0, 1.0) * (kd.point[link] - kd.point[link - 1]);
    PointJacobian Pu, Pd;
    point_jacobian(ku, link, p, Pu);
    point_jacobian(kd, link, p, Pd);
    EXPECT_LE((Pu - Pd).norm(), kSame) << "link " << link;
  }
}

/// A pose task at the state: x' random, x_des near the current TCP pose, K = 5.
Task random_pose_task(Randomizer& rnd, const Kinematics& kin) {
  Task task;
  task.space = TaskSpace::Pose;
  task.xdot = TaskVector::Zero(6);
  for (int r = 0; r < 6; ++r) task.xdot[r] = rnd.uniform(-0.5, 0.5);
  DesiredPose pose;
  pose.position = kin.tcp() + rnd.vector(-0.01, 0.01);
  pose.orientation = Eigen::Quaterniond(kin.tcp_rotation) *
                     Eigen::Quaterniond(Eigen::AngleAxisd(rnd.uniform(-0.02, 0.02), rnd.unit_vector()));
  task.x_des = pose;
  task.K = TaskVector::Constant(6, 5.0);
  return task;
}

void expect_same_rows(const ConstraintSet& a, const ConstraintSet& b) {
  ASSERT_EQ(a.size(), b.size());
  for (int k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].link, b[k].link) << "row " << k;
    EXPECT_EQ(a[k].obstacle, b[k].obstacle) << "row " << k;
    EXPECT_EQ(a[k].kind, b[k].kind) << "row " << k;
    EXPECT_NEAR(a[k].f, b[k].f, kSame) << "row " << k;
    EXPECT_NEAR(a[k].cone_weight, b[k].cone_weight, kSame) << "row " << k;
    expect_near(a[k].g_a, b[k].g_a, kSame, "g_a of row " + std::to_string(k));
    expect_near(a[k].g_b, b[k].g_b, kSame, "g_b of row " + std::to_string(k));
  }
}

TEST(UrdfRobot, Irb140RowsAndDeltaEqualTheManufacturerDhOnEveryBackend) {
  const Robot urdf = load_robot(robot_file("abb_irb140_urdf.json"));
  const Robot dh = load_robot(robot_file("abb_irb140_manufacturer.json"));
  int compared = 0, positive = 0;
  for (int c = 0; c < test::test_count(12); ++c) {
    Randomizer rnd("UrdfRobot.Irb140Delta", static_cast<std::uint64_t>(c));
    SCOPED_TRACE(rnd.context());
    CycleInput in;
    in.q = random_q(rnd, dh);
    in.qdot_nom = rnd.joint_vector(6, -1.0, 1.0);
    Kinematics kin;
    forward_kinematics(dh, in.q, kin);
    std::vector<Obstacle> obstacles;
    for (int o = rnd.integer(1, 3); o > 0; --o) obstacles.push_back(rnd.obstacle_near(kin, 0.5, 0.05, 0.6));
    const Task task = random_pose_task(rnd, kin);
    in.obstacles = obstacles.data();
    in.obstacle_count = static_cast<int>(obstacles.size());
    in.task = &task;
    for (const Backend& backend : backends()) {
      if (backend.slow && c % 4 != 0) continue;
      for (Formulation f : {Formulation::Eq14, Formulation::Eq12, Formulation::Eq11, Formulation::Exact}) {
        for (CapsuleRule rule : {CapsuleRule::Nearest, CapsuleRule::Sound}) {
          const std::unique_ptr<Solver> su = backend.make(), sd = backend.make();
          if (!su->supports(f, rule)) continue;
          CycleOptions options;
          options.formulation = f;
          options.capsule_rule = rule;
          SafetyCycle cu(urdf, options, *su), cd(dh, options, *sd);
          CycleOutput ou, od;
          cu.update(in, ou);
          cd.update(in, od);
          SCOPED_TRACE(std::string(backend.name) + " " + std::string(to_string(f)));
          EXPECT_EQ(ou.status, od.status);
          EXPECT_NEAR(ou.delta, od.delta, kSame);
          EXPECT_NEAR(ou.min_clearance, od.min_clearance, kSame);
          expect_same_rows(cu.rows(), cd.rows());
          ++compared;
          if (od.delta > 0.0) ++positive;
        }
      }
    }
  }
  EXPECT_GT(positive, compared / 4) << "most states should let the robot move";
}

TEST(UrdfRobot, IiwaFlangeAndTaskJacobianEqualItsDhFile) {
  const Robot urdf = load_robot(robot_file("kuka_iiwa14_urdf.json"));
  const Robot dh = load_robot(robot_file("kuka_iiwa14.json"));
  ASSERT_EQ(urdf.dof(), 7);
  for (int i = 0; i < 7; ++i) {
    EXPECT_NEAR(*urdf.joints[static_cast<size_t>(i)].qdot_max, *dh.joints[static_cast<size_t>(i)].qdot_max, 1e-15);
  }
  for (int c = 0; c < test::test_count(200); ++c) {
    Randomizer rnd("UrdfRobot.Iiwa", static_cast<std::uint64_t>(c));
    SCOPED_TRACE(rnd.context());
    const auto [ku, kd] = expect_same_flange_and_jacobian(urdf, dh, random_q(rnd, dh));
    // Each joint origin of the URDF lies on the DH chain's joint axis.
    for (int j = 0; j < 7; ++j) {
      const Vector3 off = ku.point[j] - kd.point[j];
      EXPECT_LE((off - off.dot(kd.z[j]) * kd.z[j]).norm(), kSame) << "joint " << j + 1;
    }
  }
}

fs::path scratch() { return test::scratch_dir("urdf_test"); }

void write(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

TEST(UrdfRobot, RandomDhChainsWrittenAsUrdfGiveTheSameKinematics) {
  for (int c = 0; c < test::test_count(100); ++c) {
    Randomizer rnd("UrdfRobot.RandomDh", static_cast<std::uint64_t>(c));
    SCOPED_TRACE(rnd.context());
    Robot dh = rnd.robot(1, 12, 0.3);
    for (DhJoint& j : dh.joints) {
      if (rnd.chance(0.5)) j.qdot_max = rnd.uniform(0.5, 3.0);
      if (rnd.chance(0.5)) {
        j.q_min = rnd.uniform(-3.0, -0.5);
        j.q_max = rnd.uniform(0.5, 3.0);
      }
    }
    write(scratch() / "random.urdf", test::urdf_of(dh));
    write(scratch() / "random.json", test::sidecar_of(dh, "random.urdf"));
    const Robot urdf = load_robot((scratch() / "random.json").string());
    ASSERT_EQ(urdf.dof(), dh.dof());
    ASSERT_EQ(urdf.link_count(), dh.link_count());
    for (int i = 0; i < dh.dof(); ++i) {
      const DhJoint& u = urdf.joints[static_cast<size_t>(i)];
      const DhJoint& d = dh.joints[static_cast<size_t>(i)];
      EXPECT_EQ(u.qdot_max.has_value(), d.qdot_max.has_value());
      EXPECT_EQ(u.q_min.has_value(), d.q_min.has_value());
      EXPECT_EQ(u.braking_time, d.braking_time);
    }
    const auto [ku, kd] = expect_same_flange_and_jacobian(urdf, dh, rnd.joint_vector(dh.dof(), -3.0, 3.0));
    for (int k = 0; k < kd.point_count(); ++k) expect_near(ku.point[k], kd.point[k], kSame, "P_" + std::to_string(k));
  }
}

// ------------------------------------------------------------------ a general chain

struct UrdfJointSpec {
  const char* type;
  Vector3 xyz, rpy, axis;
};

// Revolute, fixed, prismatic, continuous, revolute with tilted origins and axes, then a tip.
const std::vector<UrdfJointSpec>& general_chain() {
  static const std::vector<UrdfJointSpec> chain = {
      {"revolute", {0.1, -0.2, 0.3}, {0.3, -0.2, 0.5}, {0.3, 0.4, 0.866}},
      {"fixed", {0.0, 0.15, 0.05}, {-0.4, 0.1, 1.2}, {0, 0, 1}},
      {"prismatic", {0.2, 0.0, 0.1}, {0.0, 0.7, 0.0}, {1.0, 1.0, 0.0}},
      {"continuous", {0.0, 0.3, 0.0}, {1.0, 0.0, -0.3}, {0.0, -1.0, 0.0}},
      {"revolute", {0.25, 0.05, -0.1}, {0.2, 0.2, 0.2}, {-0.5, 0.2, 0.1}},
      {"fixed", {0.05, 0.0, 0.12}, {0.0, -1.0, 0.4}, {0, 0, 1}},
  };
  return chain;
}

std::string vec(const Vector3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g", v.x(), v.y(), v.z());
  return buf;
}

std::string general_urdf() {
  std::string links = "<link name=\"l0\"/>", joints;
  for (size_t i = 0; i < general_chain().size(); ++i) {
    const UrdfJointSpec& s = general_chain()[i];
    links += "<link name=\"l" + std::to_string(i + 1) + "\"/>";
    joints += std::string("<joint name=\"j") + std::to_string(i + 1) + "\" type=\"" + s.type + "\"><parent link=\"l" +
              std::to_string(i) + "\"/><child link=\"l" + std::to_string(i + 1) + "\"/><origin xyz=\"" + vec(s.xyz) +
              "\" rpy=\"" + vec(s.rpy) + "\"/><axis xyz=\"" + vec(s.axis) + "\"/>" +
              (std::string(s.type) == "revolute" || std::string(s.type) == "prismatic"
                   ? "<limit lower=\"-2\" upper=\"2\" effort=\"1\" velocity=\"1.5\"/>"
                   : std::string(s.type) == "continuous" ? "<limit effort=\"1\" velocity=\"2.5\"/>" : "") +
              "</joint>";
  }
  return "<?xml version=\"1.0\"?><robot name=\"general\">" + links + joints + "</robot>";
}

Robot general_robot() {
  write(scratch() / "general.urdf", general_urdf());
  write(scratch() / "general.json", R"({"urdf": "general.urdf", "braking_time": [0.3, 0.2, 0.25, 0.1]})");
  return load_robot((scratch() / "general.json").string());
}

/// URDF's own semantics, independently of the library: T_child = T_parent · origin · motion,
/// rpy as Rz(y) Ry(p) Rx(r); the joint origins (before their motion) and the tip.
std::vector<Vector3> urdf_points(const JointVector& q, Eigen::Isometry3d* tip) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  std::vector<Vector3> points;
  int i = 0;
  for (const UrdfJointSpec& s : general_chain()) {
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
    origin.translate(s.xyz);
    origin.rotate(Eigen::AngleAxisd(s.rpy.z(), Vector3::UnitZ()) * Eigen::AngleAxisd(s.rpy.y(), Vector3::UnitY()) *
                  Eigen::AngleAxisd(s.rpy.x(), Vector3::UnitX()));
    T = T * origin;
    const std::string type = s.type;
    if (type == "fixed") continue;
    points.push_back(T.translation());
    const Vector3 axis = s.axis.normalized();
    if (type == "prismatic") {
      T.translate(q[i] * axis);
    } else {
      T.rotate(Eigen::AngleAxisd(q[i], axis));
    }
    ++i;
  }
  points.push_back(T.translation());
  *tip = T;
  return points;
}

TEST(UrdfRobot, GeneralChainFollowsTheUrdfSemantics) {
  const Robot robot = general_robot();
  ASSERT_EQ(robot.dof(), 4);
  EXPECT_TRUE(robot.joints[1].prismatic);
  EXPECT_FALSE(robot.joints[2].q_min.has_value()) << "continuous: no range";
  EXPECT_NEAR(*robot.joints[2].qdot_max, 2.5, 0.0);
  EXPECT_NEAR(*robot.joints[1].q_max, 2.0, 0.0);
  for (int c = 0; c < test::test_count(100); ++c) {
    Randomizer rnd("UrdfRobot.General", static_cast<std::uint64_t>(c));
    SCOPED_TRACE(rnd.context());
    const JointVector q = rnd.joint_vector(4, -2.0, 2.0);
    Eigen::Isometry3d tip;
    const std::vector<Vector3> expected = urdf_points(q, &tip);
    Kinematics kin;
    forward_kinematics(robot, q, kin);
    ASSERT_EQ(kin.point_count(), 5);
    for (int k = 0; k < 5; ++k) expect_near(kin.point[k], expected[static_cast<size_t>(k)], 1e-12, "P_" + std::to_string(k));
    EXPECT_LE((kin.tcp_rotation - tip.rotation()).norm(), 1e-12);

    // Jacobians against central differences of the independent kinematics.
    const double h = 1e-6;
    TaskJacobian J;
    task_jacobian(kin, false, J);
    const JointVector qdot = rnd.joint_vector(4, -1.0, 1.0);
    PointVelocities v;
    point_velocities(kin, qdot, v);
    for (int j = 0; j < 4; ++j) {
      JointVector qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      Eigen::Isometry3d tp, tm;
      const std::vector<Vector3> pp = urdf_points(qp, &tp), pm = urdf_points(qm, &tm);
      for (int k = 1; k < 5; ++k) {
        PointJacobian Jp;
        point_jacobian(kin, k, kin.point[k], Jp);
        expect_near(Jp.col(j), (pp[static_cast<size_t>(k)] - pm[static_cast<size_t>(k)]) / (2 * h), kFiniteDifference,
                    "dP_" + std::to_string(k) + "/dq_" + std::to_string(j));
      }
      const Eigen::AngleAxisd turn(tp.rotation() * tm.rotation().transpose());
      expect_near(J.block<3, 1>(3, j), turn.angle() * turn.axis() / (2 * h), kFiniteDifference, "w_" + std::to_string(j));
    }
    for (int k = 0; k < 5; ++k) {
      PointJacobian Jp;
      point_jacobian(kin, k == 0 ? 1 : k, kin.point[k], Jp);
      expect_near(v[k], k == 0 ? Vector3::Zero() : Vector3(Jp * qdot), 1e-12, "v(P_" + std::to_string(k) + ")");
    }
  }
}

TEST(UrdfRobot, GeneralChainDeltaAgreesAcrossBackends) {
  const Robot robot = general_robot();
  const Backend* glpk = find_backend("glpk-simplex");
  int positive = 0;
  const int count = test::test_count(60);
  for (int c = 0; c < count; ++c) {
    Randomizer rnd("UrdfRobot.GeneralDelta", static_cast<std::uint64_t>(c));
    SCOPED_TRACE(rnd.context());
    CycleInput in;
    in.q = rnd.joint_vector(4, -2.0, 2.0);
    in.qdot_nom = rnd.joint_vector(4, -1.0, 1.0);
    Kinematics kin;
    forward_kinematics(robot, in.q, kin);
    const Obstacle obstacle = rnd.obstacle_near(kin, 0.5, 0.05, 0.4);
    in.obstacles = &obstacle;
    in.obstacle_count = 1;
    Task task;
    task.space = TaskSpace::Position;
    PointJacobian Jtcp;
    point_jacobian(kin, kin.link_count(), kin.tcp(), Jtcp);
    task.xdot = Jtcp * in.qdot_nom;  // reachable: the TCP velocity of q̇_nom
    task.K = TaskVector::Zero(3);
    in.task = &task;
    // eq14: closed form against native; eq11: native against glpk-simplex (the reference).
    for (Formulation f : {Formulation::Eq14, Formulation::Eq11}) {
      const Backend* reference = f == Formulation::Eq14 ? find_backend("closed-form") : glpk;
      if (reference == nullptr) continue;
      const std::unique_ptr<Solver> native = find_backend("native")->make(), ref = reference->make();
      CycleOptions options;
      options.formulation = f;
      SafetyCycle a(robot, options, *native), b(robot, options, *ref);
      CycleOutput oa, ob;
      a.update(in, oa);
      b.update(in, ob);
      EXPECT_EQ(oa.status, ob.status) << to_string(f);
      EXPECT_NEAR(oa.delta, ob.delta, std::max(1e-7, reference->delta_tolerance)) << to_string(f);
      if (ob.delta > 0.0 && ob.delta < 1.0) ++positive;
    }
  }
  EXPECT_GT(positive, count / 4) << "the obstacle should slow the robot in many states";
}

TEST(UrdfRobot, SidecarLinkRadiiGiveTheDhFilesDelta) {
  write(scratch() / "irb140_radii.json", R"({"urdf": ")" + robot_file("abb_irb140.urdf") +
                                             R"(", "tip": "tool0", "braking_time": [0.377, 0.351, 0.296, 0.232, 0.267, 0.245],
      "link_radius": [0.1, 0.08, 0.0, 0.06, 0.0, 0.04]})");
  const Robot urdf = load_robot((scratch() / "irb140_radii.json").string());
  Robot dh = load_robot(robot_file("abb_irb140_manufacturer.json"));
  dh.link_radius = {0.1, 0.08, 0.0, 0.06, 0.0, 0.04};
  ASSERT_EQ(urdf.link_radius, dh.link_radius);
  const Scenario sc = load_scenario(test::source_dir() + "/data/scenarios/irb140_manufacturer_pose.json");
  CycleInput in;
  in.q = sc.q;
  in.qdot_nom = sc.qdot;
  in.obstacles = sc.obstacles.data();
  in.obstacle_count = static_cast<int>(sc.obstacles.size());
  in.task = &*sc.task;
  const auto delta_of = [&](const Robot& robot) {
    const std::unique_ptr<Solver> solver = find_backend("native")->make();
    CycleOptions options;
    options.formulation = Formulation::Eq11;
    SafetyCycle cycle(robot, options, *solver);
    CycleOutput out;
    cycle.update(in, out);
    return out.delta;
  };
  const double with_radii = delta_of(urdf);
  EXPECT_NEAR(with_radii, delta_of(dh), kSame);
  EXPECT_LT(with_radii, delta_of(sc.robot) - 0.01) << "the radii slow the robot";
  write(scratch() / "irb140_radii.json", R"({"urdf": ")" + robot_file("abb_irb140.urdf") +
                                             R"(", "tip": "tool0", "braking_time": [0.377, 0.351, 0.296, 0.232, 0.267, 0.245],
      "link_radius": [0.1, 0.08]})");
  try {
    (void)load_robot((scratch() / "irb140_radii.json").string());
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "link_radius") << e.what();
  }
}

TEST(UrdfRobot, ScenarioWithAUrdfRobotRoundTrips) {
  const Robot robot = general_robot();
  write(scratch() / "general_scenario.json", R"({"robot": "general.json", "q_deg": [10, 0.05, -20, 30],
    "qdot_deg_s": [5, 0.1, 10, -5], "obstacles": [{"point": [0.4, 0.3, 0.5]}]})");
  const Scenario sc = load_scenario((scratch() / "general_scenario.json").string());
  EXPECT_NEAR(sc.q[1], 0.05, 1e-15) << "a prismatic joint's entry of q_deg is metres";
  EXPECT_NEAR(sc.q[0], 10.0 * 3.14159265358979323846 / 180.0, 1e-15);
  EXPECT_NEAR(sc.qdot[1], 0.1, 1e-15);
  const Scenario back = parse_scenario(scenario_to_json(sc), (scratch() / "printed.json").string());
  ASSERT_TRUE(back.robot.chain.has_value());
  EXPECT_EQ(back.robot.chain->urdf, sc.robot.chain->urdf);
  EXPECT_LE((back.q - sc.q).norm(), 1e-15);
  EXPECT_LE((back.qdot - sc.qdot).norm(), 1e-15);
  Kinematics a, b;
  forward_kinematics(sc.robot, sc.q, a);
  forward_kinematics(back.robot, back.q, b);
  for (int k = 0; k < a.point_count(); ++k) expect_near(a.point[k], b.point[k], 0.0, "P_" + std::to_string(k));
}

// ------------------------------------------------------------------ bad input

struct BadCase {
  const char* what;
  std::string urdf;      ///< URDF text ("" = the general chain)
  std::string sidecar;   ///< sidecar JSON
  const char* file;      ///< "urdf" or "sidecar": which file the message must name
  const char* field;     ///< the field the message must name
};

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

std::vector<BadCase> bad_cases() {
  const std::string ok = R"({"urdf": "bad.urdf", "braking_time": [0.3, 0.2, 0.25, 0.1]})";
  const std::string g = general_urdf();
  const std::string branch = replace(g, "</robot>",
                                     "<link name=\"side\"/><joint name=\"js\" type=\"fixed\"><parent link=\"l2\"/>"
                                     "<child link=\"side\"/></joint></robot>");
  return {
      {"tip is not a link", g, R"({"urdf": "bad.urdf", "tip": "hand", "braking_time": [0.3]})", "sidecar", "tip"},
      {"base is not a link", g, R"({"urdf": "bad.urdf", "base": "floor", "braking_time": [0.3]})", "sidecar", "base"},
      {"tip not below base", g, R"({"urdf": "bad.urdf", "base": "l3", "tip": "l1", "braking_time": [0.3]})", "sidecar",
       "tip"},
      {"no moving joint", g, R"({"urdf": "bad.urdf", "base": "l5", "tip": "l6", "braking_time": []})", "sidecar", "tip"},
      {"branching without a tip", branch, ok, "urdf", "link \"l2\""},
      {"floating joint", replace(g, "type=\"continuous\"", "type=\"floating\""), ok, "urdf", "joint \"j4\".type"},
      {"planar joint", replace(g, "type=\"prismatic\"", "type=\"planar\""), ok, "urdf", "joint \"j3\".type"},
      {"mimic joint", replace(g, "<axis xyz=\"0 -1 0\"/>", "<axis xyz=\"0 -1 0\"/><mimic joint=\"j1\"/>"), ok, "urdf",
       "joint \"j4\".mimic"},
      {"zero axis", replace(g, "<axis xyz=\"0 -1 0\"/>", "<axis xyz=\"0 0 0\"/>"), ok, "urdf", "joint \"j4\".axis"},
      {"not XML", "<robot name=\"x\"><link name=", ok, "urdf", "URDF"},
      {"a link with two parents",
       replace(g, "</robot>", "<joint name=\"jx\" type=\"fixed\"><parent link=\"l0\"/><child link=\"l3\"/></joint></robot>"),
       ok, "urdf", "link \"l3\""},
      {"missing braking_time", g, R"({"urdf": "bad.urdf"})", "sidecar", "braking_time"},
      {"braking_time of the wrong size", g, R"({"urdf": "bad.urdf", "braking_time": [0.3, 0.2]})", "sidecar",
       "braking_time"},
      {"negative braking time", g, R"({"urdf": "bad.urdf", "braking_time": [0.3, -0.2, 0.25, 0.1]})", "sidecar",
       "braking_time[1]"},
      {"URDF file missing", g, R"({"urdf": "nowhere.urdf", "braking_time": [0.3]})", "sidecar", "urdf"},
      {"urdf not a string", g, R"({"urdf": 3, "braking_time": [0.3]})", "sidecar", "urdf"},
      {"unknown key", g, R"({"urdf": "bad.urdf", "braking_time": [0.3, 0.2, 0.25, 0.1], "joints": []})", "sidecar",
       "joints"},
      {"negative speed limit", replace(g, "velocity=\"2.5\"", "velocity=\"-1\""), ok, "urdf", "joint \"j4\".limit.velocity"},
      {"inverted range", replace(g, "lower=\"-2\" upper=\"2\"", "lower=\"2\" upper=\"-2\""), ok, "urdf",
       "joint \"j1\".limit.lower"},
  };
}

TEST(UrdfRobot, BadUrdfsAndSidecarsNameTheFileAndField) {
  for (const BadCase& c : bad_cases()) {
    SCOPED_TRACE(c.what);
    write(scratch() / "bad.urdf", c.urdf);
    write(scratch() / "bad.json", c.sidecar);
    const std::string sidecar = (scratch() / "bad.json").string();
    const std::string urdf = (scratch() / "bad.urdf").string();
    try {
      (void)load_robot(sidecar);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), std::string(c.file) == "urdf" ? urdf : sidecar) << e.what();
      EXPECT_NE(e.field().find(c.field), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace pathsafe

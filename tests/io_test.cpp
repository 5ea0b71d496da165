// File formats (data/README.md): robot and scenario JSON, degrees → radians, the round trip
// scenario_to_json → parse_scenario, and one test per kind of bad input, each checking the
// field the message names.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "pathsafe/io.hpp"
#include "pathsafe/pc/skeleton.hpp"
#include "support/process.hpp"
#include "support/robots.hpp"

namespace pathsafe {
namespace {

using test::deg;
using test::kPi;
// Degrees ↔ radians in the round trip is not bit-exact; a few ulps of slack.
constexpr double kRoundTripTol = 1e-12;

std::string data(const std::string& rel) { return test::source_dir() + "/" + rel; }
std::string robot_path() { return data("data/robots/abb_irb140.json"); }

// A minimal valid scenario around the Table I robot; `extra` is spliced in at the end.
std::string scenario_text(const std::string& obstacles = R"([{"point": [0.5, 0.48, -0.48]}])",
                          const std::string& extra = "", const std::string& q = "[20, -20, 40, 0, 0, 0]") {
  return "{\"robot\": \"" + robot_path() + "\", \"q_deg\": " + q +
         ", \"qdot_deg_s\": [100, 20, 50, 0, 10, 10], \"obstacles\": " + obstacles + extra + "}";
}

// An inline two-joint robot; `joint0` replaces the first joint's object.
std::string inline_robot(const std::string& joint0 =
                             R"({"a": 0.07, "d": 0, "alpha_deg": 90, "theta_offset_deg": 0, "braking_time": 0.3})",
                         const std::string& extra = "") {
  return R"({"name": "two-link", "joints": [)" + joint0 +
         R"(, {"a": 0.36, "d": 0, "alpha_deg": 0, "theta_offset_deg": 0, "braking_time": 0.2}])" + extra + "}";
}
std::string inline_scenario(const std::string& robot, const std::string& extra = "") {
  return R"({"robot": )" + robot + R"(, "q_deg": [10, 20], "qdot_deg_s": [30, 40], "obstacles": [])" + extra + "}";
}

// Runs `fn`, expecting an InputError for `field` whose message names `file`.
void expect_input_error(const std::function<void()>& fn, const std::string& field, const std::string& file = "mem.json") {
  try {
    fn();
    ADD_FAILURE() << "no InputError; expected one for field '" << field << "'";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line: " << e.what();
  }
}
void expect_bad_scenario(const std::string& text, const std::string& field) {
  expect_input_error([&] { parse_scenario(text, "mem.json"); }, field);
}

// ---------------------------------------------------------------- robot files

TEST(IoRobot, TableOneFileMatchesThePaperInRadians) {
  const Robot r = load_robot(robot_path());
  const Robot expected = test::irb140_table1();
  ASSERT_EQ(r.dof(), 6);
  EXPECT_FALSE(r.has_tool());
  EXPECT_FALSE(r.name.empty());
  for (int i = 0; i < 6; ++i) {
    const DhJoint &j = r.joints[static_cast<size_t>(i)], &e = expected.joints[static_cast<size_t>(i)];
    EXPECT_DOUBLE_EQ(j.a, e.a) << "joint " << i;
    EXPECT_DOUBLE_EQ(j.d, e.d) << "joint " << i;
    EXPECT_NEAR(j.alpha, e.alpha, 1e-15) << "joint " << i;
    EXPECT_NEAR(j.theta_offset, e.theta_offset, 1e-15) << "joint " << i;
    EXPECT_DOUBLE_EQ(j.braking_time, e.braking_time) << "joint " << i;
  }
  ASSERT_TRUE(r.joints[0].qdot_max.has_value());
  EXPECT_NEAR(*r.joints[0].qdot_max, deg(200), 1e-15);
  ASSERT_TRUE(r.joints[1].q_min && r.joints[1].q_max);
  EXPECT_NEAR(*r.joints[1].q_min, deg(-90), 1e-15);
  EXPECT_NEAR(*r.joints[1].q_max, deg(110), 1e-15);
  EXPECT_TRUE(r.has_speed_limits());
}

TEST(IoRobot, EveryShippedRobotLoadsWithItsDocumentaryKeys) {
  for (const char* name : {"abb_irb140.json", "abb_irb140_manufacturer.json", "kuka_iiwa14.json"}) {
    SCOPED_TRACE(name);
    EXPECT_NO_THROW(load_robot(data(std::string("data/robots/") + name)));
  }
  EXPECT_EQ(load_robot(data("data/robots/kuka_iiwa14.json")).dof(), 7);
  EXPECT_NEAR(load_robot(data("data/robots/abb_irb140_manufacturer.json")).joints[5].theta_offset, kPi, 1e-15);
}

TEST(IoRobot, ToolAndOptionalLimits) {
  const Scenario sc = parse_scenario(
      inline_scenario(inline_robot(R"({"a": 0.07, "d": 0.1, "alpha_deg": -90, "theta_offset_deg": 45,
                                        "braking_time": 0.3, "qdot_max_deg_s": 90, "q_min_deg": -10,
                                        "q_max_deg": 10, "_comment": "ignored", "notes": ["also", "ignored"]})",
                                   R"(, "tool": {"translation": [0, 0, 0.12], "description": "gripper"})")),
      "mem.json");
  ASSERT_TRUE(sc.robot.tool.has_value());
  EXPECT_EQ(*sc.robot.tool, Vector3(0, 0, 0.12));
  const DhJoint& j = sc.robot.joints[0];
  EXPECT_NEAR(j.alpha, deg(-90), 1e-15);
  EXPECT_NEAR(j.theta_offset, deg(45), 1e-15);
  EXPECT_NEAR(*j.qdot_max, deg(90), 1e-15);
  EXPECT_NEAR(*j.q_min, deg(-10), 1e-15);
  EXPECT_NEAR(*j.q_max, deg(10), 1e-15);
  EXPECT_FALSE(sc.robot.joints[1].qdot_max.has_value());
  EXPECT_FALSE(sc.robot.has_speed_limits());
}

TEST(IoRobot, LinkRadiusIsOnePerLinkToolIncluded) {
  const Scenario bare = parse_scenario(inline_scenario(inline_robot()), "mem.json");
  EXPECT_TRUE(bare.robot.link_radius.empty());
  EXPECT_EQ(bare.robot.radius_of_link(2), 0.0);
  const std::string with_tool = R"(, "tool": {"translation": [0, 0, 0.1]}, "link_radius": [0.08, 0, 0.025])";
  const Scenario sc = parse_scenario(
      inline_scenario(inline_robot(
          R"({"a": 0.07, "d": 0, "alpha_deg": 90, "theta_offset_deg": 0, "braking_time": 0.3})", with_tool)),
      "mem.json");
  EXPECT_EQ(sc.robot.link_radius, (std::vector<double>{0.08, 0.0, 0.025}));
  EXPECT_EQ(sc.robot.radius_of_link(1), 0.08);
  EXPECT_EQ(sc.robot.radius_of_link(3), 0.025);  // the tool segment
  EXPECT_EQ(parse_scenario(scenario_to_json(sc), "roundtrip.json").robot.link_radius, sc.robot.link_radius);
}

// ---------------------------------------------------------------- scenario files

TEST(IoScenario, DegreesBecomeRadiansAndDefaultsApply) {
  const Scenario sc = parse_scenario(scenario_text(), "mem.json");
  ASSERT_EQ(sc.q.size(), 6);
  ASSERT_EQ(sc.qdot.size(), 6);
  const double q_deg[] = {20, -20, 40, 0, 0, 0}, qdot_deg[] = {100, 20, 50, 0, 10, 10};
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(sc.q[i], deg(q_deg[i]), 1e-15);
    EXPECT_NEAR(sc.qdot[i], deg(qdot_deg[i]), 1e-15);
  }
  ASSERT_EQ(sc.obstacles.size(), 1u);
  EXPECT_TRUE(sc.obstacles[0].is_point());
  EXPECT_EQ(sc.obstacles[0].c0, Vector3(0.5, 0.48, -0.48));
  EXPECT_EQ(sc.t_react, 0.0);
  EXPECT_EQ(sc.t_comm, 0.0);
  EXPECT_FALSE(sc.task.has_value());
}

TEST(IoScenario, RobotPathIsRelativeToTheScenarioFile) {
  const Scenario sc = load_scenario(data("data/scenarios/fig3.json"));
  EXPECT_EQ(sc.robot.dof(), 6);
  EXPECT_EQ(sc.obstacles.size(), 5u);
  EXPECT_FALSE(sc.obstacles[3].is_point());
  EXPECT_DOUBLE_EQ(sc.obstacles[3].radius, 0.05);
  // The same text parsed under a source name in data/scenarios/ resolves the same robot.
  const std::string text = R"({"robot": "../robots/abb_irb140.json", "q_deg": [0,0,0,0,0,0],
                               "qdot_deg_s": [0,0,0,0,0,0], "obstacles": []})";
  EXPECT_EQ(parse_scenario(text, data("data/scenarios/virtual.json")).robot.name, sc.robot.name);
  expect_input_error([&] { parse_scenario(text, data("tests/virtual.json")); }, "robot", "virtual.json");
}

TEST(IoScenario, QuaternionIsNormalisedAndKMayBePerRow) {
  const Scenario sc = parse_scenario(
      scenario_text("[]", R"(, "task": {"space": "pose", "xdot": [0.1, 0, 0, 0, 0, 0.2],
          "x_des": {"position": [0.5, 0.1, -0.5], "quaternion_wxyz": [2, 0, 0, 2]}, "K": [1, 2, 3, 4, 5, 6]})"),
      "mem.json");
  ASSERT_TRUE(sc.task && sc.task->x_des);
  const Eigen::Quaterniond& q = sc.task->x_des->orientation;
  EXPECT_NEAR(q.norm(), 1.0, 1e-15);
  EXPECT_NEAR(q.w(), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(q.z(), std::sqrt(0.5), 1e-15);
  EXPECT_EQ(sc.task->size(), 6);
  EXPECT_EQ(sc.task->K[5], 6.0);
  EXPECT_EQ(sc.task->xdot[5], 0.2);
}

TEST(IoScenario, PositionTaskNeedsOnlyAPosition) {
  const Scenario sc = parse_scenario(
      scenario_text("[]", R"(, "task": {"space": "position", "xdot": [0.1, 0.2, 0.3],
                             "x_des": {"position": [0.5, 0.1, -0.5]}, "K": 2})"),
      "mem.json");
  ASSERT_TRUE(sc.task);
  EXPECT_TRUE(sc.task->position_only());
  EXPECT_EQ(sc.task->K.size(), 3);
  EXPECT_EQ(sc.task->K[2], 2.0);
  // Without x_des, K is optional.
  EXPECT_NO_THROW(parse_scenario(scenario_text("[]", R"(, "task": {"space": "position", "xdot": [0, 0, 0]})"), "m"));
}

TEST(IoScenario, EveryShippedScenarioLoads) {
  for (const char* name : {"fig3.json", "fig3_position.json", "fig3_wrist_bent.json", "free_space.json",
                           "contact.json", "contact_forearm.json", "iiwa_pose.json"}) {
    SCOPED_TRACE(name);
    EXPECT_NO_THROW(load_scenario(data(std::string("data/scenarios/") + name)));
  }
}

// ---------------------------------------------------------------- round trip

void expect_same(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.robot.name, b.robot.name);
  ASSERT_EQ(a.robot.dof(), b.robot.dof());
  for (int i = 0; i < a.robot.dof(); ++i) {
    const DhJoint &x = a.robot.joints[static_cast<size_t>(i)], &y = b.robot.joints[static_cast<size_t>(i)];
    EXPECT_EQ(x.a, y.a);
    EXPECT_EQ(x.d, y.d);
    EXPECT_NEAR(x.alpha, y.alpha, kRoundTripTol);
    EXPECT_NEAR(x.theta_offset, y.theta_offset, kRoundTripTol);
    EXPECT_EQ(x.braking_time, y.braking_time);
    ASSERT_EQ(x.qdot_max.has_value(), y.qdot_max.has_value());
    if (x.qdot_max) { EXPECT_NEAR(*x.qdot_max, *y.qdot_max, kRoundTripTol); }
    ASSERT_EQ(x.q_min.has_value(), y.q_min.has_value());
    if (x.q_min) { EXPECT_NEAR(*x.q_min, *y.q_min, kRoundTripTol); }
    ASSERT_EQ(x.q_max.has_value(), y.q_max.has_value());
    if (x.q_max) { EXPECT_NEAR(*x.q_max, *y.q_max, kRoundTripTol); }
  }
  ASSERT_EQ(a.robot.tool.has_value(), b.robot.tool.has_value());
  if (a.robot.tool) { EXPECT_EQ(*a.robot.tool, *b.robot.tool); }
  EXPECT_EQ(a.robot.link_radius, b.robot.link_radius);
  ASSERT_EQ(a.q.size(), b.q.size());
  for (Eigen::Index i = 0; i < a.q.size(); ++i) {
    EXPECT_NEAR(a.q[i], b.q[i], kRoundTripTol);
    EXPECT_NEAR(a.qdot[i], b.qdot[i], kRoundTripTol);
  }
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (size_t k = 0; k < a.obstacles.size(); ++k) {
    EXPECT_EQ(a.obstacles[k].kind, b.obstacles[k].kind);
    EXPECT_EQ(a.obstacles[k].c0, b.obstacles[k].c0);
    EXPECT_EQ(a.obstacles[k].c1, b.obstacles[k].c1);
    EXPECT_EQ(a.obstacles[k].radius, b.obstacles[k].radius);
  }
  EXPECT_EQ(a.t_react, b.t_react);
  EXPECT_EQ(a.t_comm, b.t_comm);
  ASSERT_EQ(a.task.has_value(), b.task.has_value());
  if (!a.task) return;
  EXPECT_EQ(a.task->space, b.task->space);
  EXPECT_EQ(a.task->xdot, b.task->xdot);
  EXPECT_EQ(a.task->K, b.task->K);
  ASSERT_EQ(a.task->x_des.has_value(), b.task->x_des.has_value());
  if (a.task->x_des) {
    EXPECT_EQ(a.task->x_des->position, b.task->x_des->position);
    EXPECT_LT((a.task->x_des->orientation.coeffs() - b.task->x_des->orientation.coeffs()).norm(), 1e-15);
  }
}

TEST(IoRoundTrip, BuiltScenarioWithEveryFieldSurvives) {
  Scenario sc;
  sc.robot = test::irb140_table1_with_tool(Vector3(0.01, -0.02, 0.15));
  sc.robot.name = "round trip \"quoted\" robot";
  sc.robot.joints[0].qdot_max = deg(200);
  sc.robot.joints[2].q_min = deg(-230);
  sc.robot.joints[2].q_max = deg(50);
  sc.robot.joints[3].theta_offset = 0.123456789;
  sc.robot.link_radius = {0.08, 0.07, 0.06, 0.05, 0.04, 1.0 / 30.0, 0.0};  // six links and the tool
  sc.q = test::joints_deg({20, -20, 40, 0, 30, 0});
  sc.qdot = test::joints_deg({100, 20, 50, 0, 10, 10});
  sc.obstacles = {Obstacle::point(Vector3(0.1, 0.2, 0.3)),
                  Obstacle::capsule(Vector3(0.75, 0.45, -0.35), Vector3(0.55, 0.55, -0.15), 0.05),
                  Obstacle::capsule(Vector3(1.0 / 3.0, 0, 0), Vector3(1.0 / 3.0, 0, 0), 0.0)};
  sc.t_react = 0.02;
  sc.t_comm = 0.1;
  Task task;
  task.space = TaskSpace::Pose;
  task.xdot = TaskVector::Zero(6);
  task.xdot << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  task.K = TaskVector::Constant(6, 5.0);
  task.K[2] = 7.5;
  DesiredPose pose;
  pose.position = Vector3(0.55, 0.2, -0.52);
  pose.orientation = Eigen::Quaterniond(0.0733, -0.8925, -0.1574, -0.4162).normalized();
  task.x_des = pose;
  sc.task = task;

  const std::string text = scenario_to_json(sc);
  const Scenario back = parse_scenario(text, "roundtrip.json");
  expect_same(sc, back);
}

TEST(IoRoundTrip, ShippedScenariosSurvive) {
  for (const char* name : {"fig3.json", "fig3_position.json", "fig3_wrist_bent.json", "iiwa_pose.json"}) {
    SCOPED_TRACE(name);
    const Scenario sc = load_scenario(data(std::string("data/scenarios/") + name));
    expect_same(sc, parse_scenario(scenario_to_json(sc), "roundtrip.json"));
  }
}

TEST(IoRoundTrip, TaskWithoutDesiredPoseHasNoGainInTheOutput) {
  const Scenario sc = parse_scenario(scenario_text("[]", R"(, "task": {"space": "pose", "xdot": [0,0,0,0,0,1]})"), "m");
  const std::string text = scenario_to_json(sc);
  EXPECT_EQ(text.find("\"K\""), std::string::npos) << text;
  expect_same(sc, parse_scenario(text, "m"));
}

// ---------------------------------------------------------------- bad input: files and JSON

TEST(IoBadInput, MissingFile) {
  const std::string path = data("tests/data/bad/does_not_exist.json");
  expect_input_error([&] { load_scenario(path); }, "file", "does_not_exist.json");
  expect_input_error([&] { load_robot(path); }, "file", "does_not_exist.json");
  expect_input_error([&] { load_scenario(data("tests/data/bad")); }, "file", "bad");
}

TEST(IoBadInput, MalformedJsonGivesTheParserPosition) {
  try {
    parse_scenario("{\"robot\": \"x\",\n \"q_deg\": [1, 2,]\n}", "mem.json");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "JSON");
    EXPECT_NE(std::string(e.what()).find("(byte "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
  }
  expect_bad_scenario("", "JSON");
  expect_bad_scenario("{\"q_deg\": [NaN]}", "JSON");  // JSON has no NaN literal
  expect_input_error([&] { load_scenario(data("tests/data/bad/malformed.json")); }, "JSON", "malformed.json");
}

TEST(IoBadInput, NonFiniteNumbersNameTheirField) {
  expect_bad_scenario(scenario_text(R"([{"point": [0.5, 1e999, -0.48]}])"), "obstacles[0].point[1]");
  expect_bad_scenario(scenario_text(R"([{"point": [0.5, 0.4, 0.1]}, {"capsule": {"a": [0,0,0], "b": [0,0,1], "radius": -1e400}}])"),
                      "obstacles[1].capsule.radius");
  expect_bad_scenario(scenario_text("[]", R"(, "t_react": 1e999)"), "t_react");
  expect_bad_scenario(scenario_text("[]", "", "[20, -20, 40, 1e999, 0, 0]"), "q_deg[3]");
  expect_input_error([&] { load_scenario(data("tests/data/bad/infinite_number.json")); }, "obstacles[0].point[1]",
                     "infinite_number.json");
}

TEST(IoBadInput, DuplicateKeysAreRejected) {
  expect_bad_scenario(scenario_text("[]", R"(, "t_comm": 0.1, "t_comm": 0.2)"), "t_comm");
  expect_input_error([&] { load_scenario(data("tests/data/bad/duplicate_key.json")); }, "q_deg", "duplicate_key.json");
}

TEST(IoBadInput, DocumentMustBeAnObject) {
  expect_bad_scenario("[1, 2, 3]", "(document)");
  expect_input_error([&] { parse_scenario(inline_scenario("42"), "mem.json"); }, "robot");
}

// ---------------------------------------------------------------- bad input: scenario fields

TEST(IoBadInput, ScenarioFields) {
  expect_bad_scenario(scenario_text("[]", "", "[20, -20, 40, 0, 0]"), "q_deg");
  expect_bad_scenario(scenario_text("[]", "", "[20, -20, 40, \"0\", 0, 0]"), "q_deg[3]");
  expect_bad_scenario(scenario_text("[]", "", "[20, -20, 40, true, 0, 0]"), "q_deg[3]");
  expect_bad_scenario(scenario_text("[]", "", "{}"), "q_deg");
  expect_bad_scenario(R"({"robot": ")" + robot_path() + R"(", "q_deg": [0,0,0,0,0,0], "obstacles": []})", "qdot_deg_s");
  expect_bad_scenario(R"({"q_deg": [0,0,0,0,0,0], "qdot_deg_s": [0,0,0,0,0,0], "obstacles": []})", "robot");
  expect_bad_scenario(R"({"robot": ")" + robot_path() + R"(", "q_deg": [0,0,0,0,0,0], "qdot_deg_s": [0,0,0,0,0,0]})",
                      "obstacles");
  expect_bad_scenario(scenario_text("{}"), "obstacles");
  expect_bad_scenario(scenario_text("[]", R"(, "t_reacct": 0.1)"), "t_reacct");
  expect_bad_scenario(scenario_text("[]", R"(, "t_react": -0.1)"), "t_react");
  expect_bad_scenario(scenario_text("[]", R"(, "t_comm": -0.1)"), "t_comm");
  expect_bad_scenario(scenario_text("[]", R"(, "t_comm": "0.1")"), "t_comm");
  expect_bad_scenario(scenario_text("[]", R"(, "name": 3)"), "name");
  expect_input_error([&] { load_scenario(data("tests/data/bad/q_deg_five_values.json")); }, "q_deg",
                     "q_deg_five_values.json");
  expect_input_error([&] { load_scenario(data("tests/data/bad/wrong_type.json")); }, "qdot_deg_s", "wrong_type.json");
  expect_input_error([&] { load_scenario(data("tests/data/bad/unknown_key.json")); }, "t_reacct", "unknown_key.json");
  expect_input_error([&] { load_scenario(data("tests/data/bad/negative_t_comm.json")); }, "t_comm",
                     "negative_t_comm.json");
}

TEST(IoBadInput, Obstacles) {
  expect_bad_scenario(scenario_text(R"([{"point": [0, 0, 1]}, {"capsule": {"a": [0,0,0], "b": [0,0,1], "radius": -0.1}}])"),
                      "obstacles[1].capsule.radius");
  expect_bad_scenario(scenario_text(R"([{"capsule": {"a": [0,0,0], "b": [0,0,1]}}])"), "obstacles[0].capsule.radius");
  expect_bad_scenario(scenario_text(R"([{"capsule": {"a": [0,0,0], "b": [0,1], "radius": 0.1}}])"), "obstacles[0].capsule.b");
  expect_bad_scenario(scenario_text(R"([{"capsule": {"a": [0,0,0], "b": [0,0,1], "radius": 0.1, "radus": 1}}])"),
                      "obstacles[0].capsule.radus");
  expect_bad_scenario(scenario_text(R"([{"point": [0, 0]}])"), "obstacles[0].point");
  expect_bad_scenario(scenario_text(R"([{"point": [0, 0, 1], "capsule": {"a": [0,0,0], "b": [0,0,1], "radius": 0.1}}])"),
                      "obstacles[0]");
  expect_bad_scenario(scenario_text(R"([{"description": "nothing else"}])"), "obstacles[0]");
  expect_bad_scenario(scenario_text(R"([[0, 0, 1]])"), "obstacles[0]");
  expect_bad_scenario(scenario_text(R"([{"pointt": [0, 0, 1]}])"), "obstacles[0].pointt");
  expect_input_error([&] { load_scenario(data("tests/data/bad/negative_radius.json")); }, "obstacles[1].capsule.radius",
                     "negative_radius.json");
  expect_input_error([&] { load_scenario(data("tests/data/bad/point_and_capsule.json")); }, "obstacles[0]",
                     "point_and_capsule.json");
  // A zero radius is a valid (point-like) capsule.
  EXPECT_NO_THROW(parse_scenario(scenario_text(R"([{"capsule": {"a": [0,0,0], "b": [0,0,1], "radius": 0}}])"), "m"));
}

TEST(IoBadInput, Task) {
  const auto task = [](const std::string& body) { return scenario_text("[]", ", \"task\": " + body); };
  expect_bad_scenario(task(R"({"space": "joint", "xdot": [0,0,0]})"), "task.space");
  expect_bad_scenario(task(R"({"xdot": [0,0,0]})"), "task.space");
  expect_bad_scenario(task(R"({"space": "pose", "xdot": [0,0,0]})"), "task.xdot");
  expect_bad_scenario(task(R"({"space": "position", "xdot": [0,0,0,0,0,0]})"), "task.xdot");
  expect_bad_scenario(task(R"({"space": "position"})"), "task.xdot");
  expect_bad_scenario(task(R"({"space": "pose", "xdot": [0,0,0,0,0,0],
                              "x_des": {"position": [0,0,0], "quaternion_wxyz": [0,0,0,0]}, "K": 1})"),
                      "task.x_des.quaternion_wxyz");
  expect_bad_scenario(task(R"({"space": "pose", "xdot": [0,0,0,0,0,0], "x_des": {"position": [0,0,0]}, "K": 1})"),
                      "task.x_des.quaternion_wxyz");
  expect_bad_scenario(task(R"({"space": "pose", "xdot": [0,0,0,0,0,0],
                              "x_des": {"position": [0,0,0], "quaternion_wxyz": [1,0,0,0]}})"),
                      "task.K");
  expect_bad_scenario(task(R"({"space": "position", "xdot": [0,0,0], "x_des": {"position": [0,0,0]}, "K": -1})"),
                      "task.K");
  expect_bad_scenario(task(R"({"space": "position", "xdot": [0,0,0], "x_des": {"position": [0,0,0]}, "K": [1, 2]})"),
                      "task.K");
  expect_bad_scenario(task(R"({"space": "position", "xdot": [0,0,0], "x_des": {"position": [0,0,0]}, "K": [1, 0, 2]})"),
                      "task.K[1]");
  expect_bad_scenario(task(R"({"space": "position", "xdot": [0,0,0], "x_des": {"positon": [0,0,0]}, "K": 1})"),
                      "task.x_des.positon");
  expect_bad_scenario(task(R"({"space": "position", "xdot": [0,0,0], "k": 1})"), "task.k");
  expect_input_error([&] { load_scenario(data("tests/data/bad/zero_quaternion.json")); }, "task.x_des.quaternion_wxyz",
                     "zero_quaternion.json");
}

// ---------------------------------------------------------------- bad input: robots

TEST(IoBadInput, InlineRobotFieldsArePrefixedWithRobot) {
  const std::string ok_tail = R"(, "d": 0, "alpha_deg": 90, "theta_offset_deg": 0)";
  expect_bad_scenario(inline_scenario(inline_robot(R"({"a": 0.07)" + ok_tail + R"(, "braking_time": -0.3})")),
                      "robot.joints[0].braking_time");
  expect_bad_scenario(inline_scenario(inline_robot(R"({"a": 0.07)" + ok_tail + "}")), "robot.joints[0].braking_time");
  expect_bad_scenario(inline_scenario(inline_robot(R"({"a": "x")" + ok_tail + R"(, "braking_time": 0.3})")),
                      "robot.joints[0].a");
  expect_bad_scenario(inline_scenario(inline_robot(R"({"a": 0.07)" + ok_tail + R"(, "braking_time": 0.3, "alpha": 1})")),
                      "robot.joints[0].alpha");
  expect_bad_scenario(
      inline_scenario(inline_robot(R"({"a": 0.07)" + ok_tail + R"(, "braking_time": 0.3, "qdot_max_deg_s": 0})")),
      "robot.joints[0].qdot_max_deg_s");
  expect_bad_scenario(inline_scenario(inline_robot(R"({"a": 0.07)" + ok_tail +
                                                   R"(, "braking_time": 0.3, "q_min_deg": 10, "q_max_deg": -10})")),
                      "robot.joints[0].q_min_deg");
  expect_bad_scenario(inline_scenario(inline_robot("[]")), "robot.joints[0]");
  expect_bad_scenario(inline_scenario(inline_robot(R"({"a": 0.07)" + ok_tail + R"(, "braking_time": 0.3})",
                                                   R"(, "tool": {"translation": [0, 0]})")),
                      "robot.tool.translation");
  expect_bad_scenario(inline_scenario(inline_robot(R"({"a": 0.07)" + ok_tail + R"(, "braking_time": 0.3})",
                                                   R"(, "tool": [0, 0, 0.1])")),
                      "robot.tool");
  expect_bad_scenario(inline_scenario(R"({"joints": []})"), "robot.name");
  expect_bad_scenario(inline_scenario(R"({"name": "x", "joints": []})"), "robot.joints");
  expect_bad_scenario(inline_scenario(R"({"name": "", "joints": []})"), "robot.name");
  expect_bad_scenario(inline_scenario(R"({"name": "x", "joints": {}})"), "robot.joints");
  expect_bad_scenario(inline_scenario(R"({"name": "x", "joint": []})"), "robot.joint");
  std::string many;
  for (int i = 0; i <= kMaxJoints; ++i)
    many += std::string(i ? "," : "") + R"({"a": 0.1, "d": 0, "alpha_deg": 0, "theta_offset_deg": 0, "braking_time": 0.1})";
  expect_bad_scenario(inline_scenario(R"({"name": "long", "joints": [)" + many + "]}"), "robot.joints");
  expect_input_error([&] { load_scenario(data("tests/data/bad/negative_braking_time.json")); },
                     "robot.joints[2].braking_time", "negative_braking_time.json");
}

TEST(IoBadInput, LinkRadius) {
  const std::string joint0 = R"({"a": 0.07, "d": 0, "alpha_deg": 90, "theta_offset_deg": 0, "braking_time": 0.3})";
  const auto with = [&](const std::string& value, const std::string& tool = "") {
    return inline_scenario(inline_robot(joint0, tool + R"(, "link_radius": )" + value));
  };
  expect_bad_scenario(with("[0.05]"), "robot.link_radius");                 // two links
  expect_bad_scenario(with("[0.05, 0.04, 0.03]"), "robot.link_radius");
  expect_bad_scenario(with("[0.05, 0.04]", R"(, "tool": {"translation": [0, 0, 0.1]})"), "robot.link_radius");
  expect_bad_scenario(with("[]"), "robot.link_radius");
  expect_bad_scenario(with("0.05"), "robot.link_radius");
  expect_bad_scenario(with(R"({"1": 0.05})"), "robot.link_radius");
  expect_bad_scenario(with("[0.05, -0.01]"), "robot.link_radius[1]");
  expect_bad_scenario(with(R"(["0.05", 0.04])"), "robot.link_radius[0]");
  expect_bad_scenario(with("[0.05, null]"), "robot.link_radius[1]");
  expect_bad_scenario(with("[0.05, 1e999]"), "robot.link_radius[1]");
  // A robot on its own names the field without the prefix.
  expect_input_error([&] { parse_robot(inline_robot(joint0, R"(, "link_radius": [0.1, -0.2])"), "mem.json"); },
                     "link_radius[1]");
  try {
    parse_robot(inline_robot(joint0, R"(, "link_radius": [0.1, -0.2])"), "mem.json");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("≥ 0"), std::string::npos) << e.what();
  }
}

TEST(IoBadInput, RobotFileErrorsNameTheRobotFile) {
  expect_input_error([&] { load_scenario(data("tests/data/bad/uses_bad_robot_file.json")); }, "joints[1].braking_time",
                     "robot_negative_braking_time.json");
  expect_input_error([&] { load_robot(data("tests/data/bad/robot_negative_braking_time.json")); },
                     "joints[1].braking_time", "robot_negative_braking_time.json");
  // A robot path that does not exist is the scenario's `robot` field.
  expect_input_error([&] { load_scenario(data("tests/data/bad/missing_robot_file.json")); }, "robot",
                     "missing_robot_file.json");
  expect_bad_scenario(inline_scenario("\"\""), "robot");
}

// Found by the fuzz targets (fuzz/robot_json, fuzz/path_json, fuzz/skeleton_csv): an empty JSON
// key was reported with an empty field, and a control byte in a key or a CSV cell split the
// message over two lines.
TEST(IoBadInput, EmptyKeysAndControlBytesStayOneLineNamingTheField) {
  expect_bad_scenario(scenario_text(R"([])", R"(, "": 1)"), "\"\"");
  expect_bad_scenario(scenario_text(R"([])", R"(, "a\rb\nc": 1)"), "a\rb\nc");
  expect_input_error([&] { parse_robot(inline_robot(R"({"": 0})"), "mem.json"); }, "joints[0].\"\"");
  try {
    pc::parse_skeleton_csv("t,head\r_x\n", "mem.csv");
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "line 1");
    EXPECT_EQ(std::string(e.what()).find_first_of("\r\n"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("head\\x0d_x"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pathsafe

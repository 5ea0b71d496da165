#include "urdf_chain.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <memory>
#include <mutex>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include "pathsafe/io.hpp"

namespace pathsafe {

namespace {

std::string quoted(const std::string& name) { return "\"" + name + "\""; }

/// urdfdom reports through console_bridge; its first error becomes the one-line message
/// instead of lines on stderr. console_bridge's handler is process-wide, hence the lock.
class CapturedErrors : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first.empty()) first = text;
  }
  std::string first;
};

urdf::ModelInterfaceSharedPtr parse_model(const std::string& urdf_path) {
  const std::string xml = read_text_file(urdf_path);
  static std::mutex handler_lock;
  const std::lock_guard<std::mutex> lock(handler_lock);
  CapturedErrors errors;
  console_bridge::useOutputHandler(&errors);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    if (errors.first.empty()) errors.first = e.what();
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    throw InputError(urdf_path, "URDF",
                     "not a URDF urdfdom can read" + (errors.first.empty() ? std::string() : ": " + errors.first));
  }
  // urdfdom keeps the last of two joints that name the same child: the tree is not the file's.
  for (const auto& [name, joint] : model->joints_) {
    const urdf::LinkConstSharedPtr child = model->getLink(joint->child_link_name);
    if (child && child->parent_joint && child->parent_joint->name != name) {
      throw InputError(urdf_path, "link " + quoted(child->name),
                       "has two parent joints (" + quoted(child->parent_joint->name) + ", " + quoted(name) + ")");
    }
  }
  return model;
}

urdf::LinkConstSharedPtr named_link(const urdf::ModelInterface& model, const std::string& name,
                                    const std::string& sidecar, const std::string& field) {
  urdf::LinkConstSharedPtr link = model.getLink(name);
  if (!link) throw InputError(sidecar, field, "no link " + quoted(name) + " in the URDF");
  return link;
}

/// The single leaf below `base`, following the only child at each link.
urdf::LinkConstSharedPtr only_leaf(urdf::LinkConstSharedPtr link, const std::string& urdf_path) {
  while (!link->child_links.empty()) {
    if (link->child_links.size() > 1) {
      std::string children;
      for (const auto& c : link->child_links) children += (children.empty() ? "" : ", ") + quoted(c->name);
      throw InputError(urdf_path, "link " + quoted(link->name),
                       "the chain branches here (child links " + children + "): name the tip in the robot file");
    }
    link = link->child_links.front();
  }
  return link;
}

/// The joints from `base` down to `tip`, in order.
std::vector<urdf::JointConstSharedPtr> chain_joints(const urdf::LinkConstSharedPtr& base,
                                                    const urdf::LinkConstSharedPtr& tip, const std::string& sidecar,
                                                    const std::string& tip_field) {
  std::vector<urdf::JointConstSharedPtr> joints;
  for (urdf::LinkConstSharedPtr link = tip; link != base; link = link->getParent()) {
    if (!link->parent_joint) {
      throw InputError(sidecar, tip_field, "link " + quoted(tip->name) + " is not below the base link " + quoted(base->name));
    }
    joints.push_back(link->parent_joint);
  }
  std::reverse(joints.begin(), joints.end());
  return joints;
}

RigidTransform transform_of(const urdf::Pose& pose) {
  const urdf::Rotation& r = pose.rotation;
  RigidTransform t;
  t.rotation = Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized().toRotationMatrix();
  t.translation = Vector3(pose.position.x, pose.position.y, pose.position.z);
  return t;
}

RigidTransform compose(const RigidTransform& a, const RigidTransform& b) {
  return RigidTransform{a.rotation * b.rotation, a.translation + a.rotation * b.translation};
}

/// Joint type and limits of a moving joint. URDF's velocity 0 (its default) and lower = upper
/// (an absent range) declare no limit.
DhJoint joint_data(const urdf::Joint& joint, const std::string& urdf_path) {
  DhJoint out;
  out.prismatic = joint.type == urdf::Joint::PRISMATIC;
  if (!joint.limits) return out;
  const urdf::JointLimits& limits = *joint.limits;
  const std::string at = "joint " + quoted(joint.name) + ".limit";
  if (!std::isfinite(limits.velocity) || limits.velocity < 0.0) {
    throw InputError(urdf_path, at + ".velocity", "must be finite and ≥ 0");
  }
  if (limits.velocity > 0.0) out.qdot_max = limits.velocity;
  if (joint.type == urdf::Joint::CONTINUOUS) return out;
  if (!std::isfinite(limits.lower) || !std::isfinite(limits.upper)) {
    throw InputError(urdf_path, at, "lower and upper must be finite");
  }
  if (limits.lower > limits.upper) throw InputError(urdf_path, at + ".lower", "must not exceed upper");
  if (limits.lower < limits.upper) {
    out.q_min = limits.lower;
    out.q_max = limits.upper;
  }
  return out;
}

/// A rotation that takes z onto the unit `axis`.
Matrix3 onto_axis(const Vector3& axis) {
  return Eigen::Quaterniond::FromTwoVectors(Vector3::UnitZ(), axis).toRotationMatrix();
}

}  // namespace

UrdfChain read_urdf_chain(const std::string& urdf_path, const std::string& sidecar, const std::string& at,
                          const std::optional<std::string>& base, const std::optional<std::string>& tip) {
  const std::string base_field = at.empty() ? "base" : at + ".base";
  const std::string tip_field = at.empty() ? "tip" : at + ".tip";
  const urdf::ModelInterfaceSharedPtr model = parse_model(urdf_path);
  const urdf::LinkConstSharedPtr base_link = base ? named_link(*model, *base, sidecar, base_field) : model->getRoot();
  const urdf::LinkConstSharedPtr tip_link =
      tip ? named_link(*model, *tip, sidecar, tip_field) : only_leaf(base_link, urdf_path);

  UrdfChain out;
  out.robot_name = model->getName();
  out.chain.urdf = urdf_path;
  out.chain.base = base_link->name;
  out.chain.tip = tip_link->name;
  RigidTransform since_motion;  // from the last moving frame M_k to the current link frame
  for (const urdf::JointConstSharedPtr& joint : chain_joints(base_link, tip_link, sidecar, tip_field)) {
    const std::string at = "joint " + quoted(joint->name);
    const RigidTransform origin = transform_of(joint->parent_to_joint_origin_transform);
    if (!origin.translation.allFinite() || !origin.rotation.allFinite()) {
      throw InputError(urdf_path, at + ".origin", "must be finite");
    }
    since_motion = compose(since_motion, origin);
    if (joint->type == urdf::Joint::FIXED) continue;
    if (joint->type != urdf::Joint::REVOLUTE && joint->type != urdf::Joint::CONTINUOUS &&
        joint->type != urdf::Joint::PRISMATIC) {
      throw InputError(urdf_path, at + ".type",
                       "only revolute, continuous, prismatic and fixed joints can be on the chain");
    }
    if (joint->mimic) throw InputError(urdf_path, at + ".mimic", "mimic joints are not supported on the chain");
    const Vector3 axis(joint->axis.x, joint->axis.y, joint->axis.z);
    if (!axis.allFinite() || !(axis.norm() > 0.0)) throw InputError(urdf_path, at + ".axis", "must be a non-zero finite vector");
    const Matrix3 align = onto_axis(axis.normalized());
    out.chain.origin.push_back(compose(since_motion, RigidTransform{align, Vector3::Zero()}));
    since_motion = RigidTransform{align.transpose(), Vector3::Zero()};
    out.joints.push_back(joint_data(*joint, urdf_path));
    out.joint_names.push_back(joint->name);
  }
  out.chain.origin.push_back(since_motion);
  if (out.joints.empty()) {
    throw InputError(sidecar, tip_field, "no moving joint between " + quoted(base_link->name) + " and " + quoted(tip_link->name));
  }
  return out;
}

}  // namespace pathsafe

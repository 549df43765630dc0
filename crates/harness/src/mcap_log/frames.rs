//! Link poses from the URDF joint tree, as the parent-from-child transforms that ROS's
//! `robot_state_publisher` would publish, so that Foxglove's 3D panel can place every link of
//! the URDF on `/robot_description`.
//!
//! The tree is read from the URDF text itself (not from `dynamics::Model`, which merges links
//! joined by fixed joints), so every link the URDF names gets a frame, fixed ones included.

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::mcap_log::{LogError, check_len};

/// How one URDF joint moves its child link.
#[derive(Debug, Clone, Copy)]
enum Motion {
    /// `fixed`: the child sits at the joint origin.
    Fixed,
    /// `revolute` / `continuous`: rotation by `q[index]` about the axis.
    Revolute { index: usize },
    /// `prismatic`: translation by `q[index]` along the axis.
    Prismatic { index: usize },
}

/// One edge of the URDF tree.
#[derive(Debug, Clone)]
struct TreeJoint {
    parent_link: String,
    child_link: String,
    /// The URDF `<origin>`: joint frame in the parent link's frame (URDF spec: rotation
    /// `Rz(yaw)·Ry(pitch)·Rx(roll)`, then the translation).
    parent_from_joint: Isometry3<f64>,
    /// Unit axis in the joint frame.
    axis: Unit<Vector3<f64>>,
    motion: Motion,
}

/// The URDF joint tree, with each movable joint mapped to its index in the joint vector `q`.
#[derive(Debug, Clone)]
pub struct UrdfTree {
    robot_name: String,
    root_link: String,
    joints: Vec<TreeJoint>,
    /// Length of the joint vector `q` the tree indexes into.
    nq: usize,
}

impl UrdfTree {
    /// Parses `urdf` and maps each movable joint to its position in `joint_names` (the order of
    /// `q`). Every movable joint of the URDF must appear there; floating, planar and spherical
    /// joints are refused.
    pub fn from_urdf_str(urdf: &str, joint_names: &[&str]) -> Result<UrdfTree, LogError> {
        let robot = urdf_rs::read_from_string(urdf).map_err(|e| LogError::Urdf(e.to_string()))?;
        let index_of = |name: &str| {
            joint_names
                .iter()
                .position(|n| *n == name)
                .ok_or_else(|| LogError::Urdf(format!("joint {name:?} is not in the joint vector")))
        };
        let mut joints = Vec::with_capacity(robot.joints.len());
        for j in &robot.joints {
            let motion = match &j.joint_type {
                urdf_rs::JointType::Fixed => Motion::Fixed,
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => Motion::Revolute {
                    index: index_of(&j.name)?,
                },
                urdf_rs::JointType::Prismatic => Motion::Prismatic {
                    index: index_of(&j.name)?,
                },
                other => {
                    return Err(LogError::Urdf(format!(
                        "joint {:?} has unsupported type {other:?}",
                        j.name
                    )));
                }
            };
            let [x, y, z] = j.origin.xyz.0;
            let [roll, pitch, yaw] = j.origin.rpy.0;
            let parent_from_joint = Isometry3::from_parts(
                Translation3::new(x, y, z),
                UnitQuaternion::from_euler_angles(roll, pitch, yaw),
            );
            let axis = Unit::try_new(Vector3::from(j.axis.xyz.0), 1e-12)
                .ok_or_else(|| LogError::Urdf(format!("joint {:?} has a zero axis", j.name)))?;
            joints.push(TreeJoint {
                parent_link: j.parent.link.clone(),
                child_link: j.child.link.clone(),
                parent_from_joint,
                axis,
                motion,
            });
        }
        // the root is the one link that is nobody's child
        let root_link = robot
            .links
            .iter()
            .map(|l| l.name.as_str())
            .find(|name| joints.iter().all(|j| j.child_link != *name))
            .ok_or_else(|| LogError::Urdf("no root link (every link is a child)".into()))?
            .to_owned();
        Ok(UrdfTree {
            robot_name: robot.name.clone(),
            root_link,
            joints,
            nq: joint_names.len(),
        })
    }

    /// The `<robot name="...">` attribute.
    pub fn robot_name(&self) -> &str {
        &self.robot_name
    }

    /// Name of the link that is no joint's child.
    pub fn root_link(&self) -> &str {
        &self.root_link
    }

    /// Number of joints (edges), fixed ones included.
    pub fn len(&self) -> usize {
        self.joints.len()
    }

    /// Whether the URDF has no joints at all.
    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    /// Parent and child link names of edge `i`.
    pub fn edge(&self, i: usize) -> (&str, &str) {
        let j = &self.joints[i];
        (&j.parent_link, &j.child_link)
    }

    /// `parent_from_child` of edge `i` at joint position `q` (length checked by the callers): the
    /// joint origin, then the joint's own motion (URDF spec: the child frame equals the joint
    /// frame moved by `q` about/along the axis).
    pub(super) fn parent_from_child(&self, i: usize, q: &[f64]) -> Isometry3<f64> {
        debug_assert_eq!(q.len(), self.nq);
        let j = &self.joints[i];
        let joint_from_child = match j.motion {
            Motion::Fixed => Isometry3::identity(),
            Motion::Revolute { index } => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&j.axis, q[index]),
            ),
            Motion::Prismatic { index } => Isometry3::from_parts(
                Translation3::from(j.axis.into_inner() * q[index]),
                UnitQuaternion::identity(),
            ),
        };
        j.parent_from_joint * joint_from_child
    }

    /// `root_from_link` of `link` at `q`, composed along the tree.
    pub fn root_from_link(&self, link: &str, q: &[f64]) -> Result<Isometry3<f64>, LogError> {
        check_len("q", q, self.nq)?;
        let unknown = || LogError::Urdf(format!("no link {link:?}"));
        let mut pose = Isometry3::identity();
        let mut current = link;
        // walk up to the root; the URDF is a tree, so at most `len()` edges
        for _ in 0..=self.joints.len() {
            if current == self.root_link {
                return Ok(pose);
            }
            let i = self
                .joints
                .iter()
                .position(|j| j.child_link == current)
                .ok_or_else(unknown)?;
            pose = self.parent_from_child(i, q) * pose;
            current = &self.joints[i].parent_link;
        }
        Err(unknown())
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    /// A planar two-link arm (revolute joints about z, links along x) with a fixed tool link.
    const PLANAR: &str = r#"<robot name="planar">
  <link name="base"/><link name="upper"/><link name="fore"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="j2" type="continuous"><parent link="upper"/><child link="fore"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="tool" type="fixed"><parent link="fore"/><child link="tip"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/></joint>
</robot>"#;

    #[test]
    fn planar_arm_matches_the_closed_form() {
        // the joint vector lists j2 before j1, so the tree must map names, not URDF order
        let tree = UrdfTree::from_urdf_str(PLANAR, &["j2", "j1"]).unwrap();
        assert_eq!(tree.root_link(), "base");
        assert_eq!(tree.robot_name(), "planar");
        assert_eq!(tree.len(), 3);
        let (q1, q2) = (0.7_f64, -1.9_f64);
        let tip = tree.root_from_link("tip", &[q2, q1]).unwrap();
        let expected_x = 0.5 * q1.cos() + 0.3 * (q1 + q2).cos();
        let expected_y = 0.5 * q1.sin() + 0.3 * (q1 + q2).sin();
        let p = tip.translation.vector;
        assert!(
            (p.x - expected_x).abs() < 1e-15
                && (p.y - expected_y).abs() < 1e-15
                && (p.z - 0.1).abs() < 1e-15
        );
        let (_, yaw) = tip
            .rotation
            .axis_angle()
            .map(|(a, angle)| (a, angle * a.z.signum()))
            .unwrap();
        assert!((yaw - (q1 + q2)).abs() < 1e-12, "{yaw}");
    }

    #[test]
    fn rpy_origin_follows_the_urdf_convention() {
        // URDF: R = Rz(yaw) Ry(pitch) Rx(roll); a child at x = 1 of a joint with rpy (0, 0, pi/2)
        // and a fixed child offset lands on +y
        let urdf = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
          <joint name="f" type="fixed"><parent link="a"/><child link="b"/><origin xyz="0 0 0" rpy="0 0 1.5707963267948966"/></joint>
          <joint name="g" type="fixed"><parent link="b"/><child link="c"/><origin xyz="1 0 0" rpy="0 0 0"/></joint>
        </robot>"#;
        let tree = UrdfTree::from_urdf_str(urdf, &[]).unwrap();
        let p = tree.root_from_link("c", &[]).unwrap().translation.vector;
        assert!(
            (p - nalgebra::Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-15,
            "{p}"
        );
    }

    #[test]
    fn bad_inputs_are_refused() {
        assert!(
            matches!(UrdfTree::from_urdf_str(PLANAR, &["j1"]), Err(LogError::Urdf(m)) if m.contains("j2"))
        );
        let tree = UrdfTree::from_urdf_str(PLANAR, &["j1", "j2"]).unwrap();
        assert!(matches!(
            tree.root_from_link("tip", &[0.0]),
            Err(LogError::SizeMismatch { .. })
        ));
        assert!(matches!(
            tree.root_from_link("elbow", &[0.0, 0.0]),
            Err(LogError::Urdf(_))
        ));
        assert!(UrdfTree::from_urdf_str("<robot", &[]).is_err());
    }
}

//! Building a [`Model`] from URDF text (parsed by `urdf-rs`).
//!
//! Rules, chosen to match Pinocchio's `buildModel` for a fixed-base robot:
//! - the single parentless link is the fixed world; everything rigidly attached to it is ignored
//!   by the dynamics;
//! - `revolute` and `continuous` joints become [`JointKind::Revolute`], `prismatic` joints
//!   [`JointKind::Prismatic`]; `floating`, `planar` and `spherical` joints are rejected
//!   ([`DynamicsError::UnsupportedJoint`]), and so is a type string URDF does not define;
//! - a locked joint (one the caller names, and every `<mimic>` joint, see [`crate::LockedJoint`])
//!   is a fixed joint whose placement includes its displacement at the locked position,
//!   `origin · exp(axis · q)`, as Pinocchio's `buildReducedModel` composes it;
//! - a link attached by a `fixed` joint is merged into its nearest moving ancestor: its inertia is
//!   added (parallel-axis theorem) and the placements of fixed joints are folded into the next
//!   moving joint's `parent_from_joint`;
//! - a link without `<inertial>` is massless (urdf-rs cannot tell it from `<mass value="0"/>`,
//!   which must then come with a zero inertia); a massless link is fine as long as the moving
//!   body it belongs to (with its fixed children) has positive mass
//!   ([`DynamicsError::MasslessBody`] otherwise);
//! - bodies are numbered in depth-first order from the root, children in the order of their
//!   joints in the file, so `q` follows the file for a serial chain;
//! - a joint axis is normalised (a zero axis is an error); a `continuous` joint has infinite
//!   position limits, and infinite effort and velocity limits unless `<limit>` gives them;
//!   a missing `<dynamics>` means zero friction and damping;
//! - XML elements nested more than 64 levels deep are rejected
//!   ([`DynamicsError::NestingTooDeep`]) before urdf-rs, which recurses once per level, sees them.

use std::collections::HashMap;

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::check::check_finite;
use crate::error::DynamicsError;
use crate::locked::{LockReason, LockedJoint};
use crate::model::{Body, Frame, JointKind, JointLimits, Model, RigidInertia, check_inertia};

/// Deepest XML element nesting accepted. URDF needs five levels (robot, link, visual,
/// geometry, mesh); extensions such as `<gazebo>` or `<transmission>` blocks add a few.
const MAX_NESTING: usize = 64;

/// Parses `xml` and builds the model with the joints of `locks` held at their positions; see
/// the module docs for the rules.
pub(crate) fn build(
    xml: &str,
    tool_frame: &str,
    locks: &[(String, f64)],
) -> Result<Model, DynamicsError> {
    check_nesting(xml)?;
    let robot = urdf_rs::read_from_string(xml).map_err(|e| match unknown_joint_type(xml) {
        // the parser's message for an unknown type names the type but not the joint
        Some((joint, kind)) => DynamicsError::UnsupportedJoint { joint, kind },
        None => DynamicsError::MalformedUrdf {
            message: e.to_string(),
        },
    })?;

    let mut link_index = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), i).is_some() {
            return Err(DynamicsError::DuplicateName {
                what: "link",
                name: l.name.clone(),
            });
        }
    }

    // parent_joint[link] and children[link] (joint indices, file order).
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    let mut joint_names = HashMap::new();
    for (j, joint) in robot.joints.iter().enumerate() {
        if joint_names.insert(joint.name.as_str(), j).is_some() {
            return Err(DynamicsError::DuplicateName {
                what: "joint",
                name: joint.name.clone(),
            });
        }
        let lookup = |role: &'static str, link: &str| {
            link_index
                .get(link)
                .copied()
                .ok_or_else(|| DynamicsError::MissingLink {
                    joint: joint.name.clone(),
                    role,
                    link: link.to_owned(),
                })
        };
        let parent = lookup("parent", &joint.parent.link)?;
        let child = lookup("child", &joint.child.link)?;
        if let Some(first) = parent_joint[child] {
            return Err(DynamicsError::MultipleParents {
                link: joint.child.link.clone(),
                first: robot.joints[first].name.clone(),
                second: joint.name.clone(),
            });
        }
        parent_joint[child] = Some(j);
        children[parent].push(j);
    }

    let locked = locked_joints(&robot, &joint_names, locks)?;
    let lock_of: HashMap<&str, f64> = locked
        .iter()
        .map(|l| (l.name.as_str(), l.position))
        .collect();

    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            // Every link has a parent, so following parents from any link must cycle.
            return Err(match robot.links.first() {
                Some(l) => DynamicsError::KinematicLoop {
                    link: l.name.clone(),
                },
                None => DynamicsError::NoRoot,
            });
        }
        _ => {
            return Err(DynamicsError::MultipleRoots {
                roots: roots.iter().map(|&l| robot.links[l].name.clone()).collect(),
            });
        }
    };

    // Where each link ended up: (moving body or None for the world, body_from_link).
    let mut placement: Vec<Option<(Option<usize>, Isometry3<f64>)>> = vec![None; robot.links.len()];
    placement[root] = Some((None, Isometry3::identity()));
    let mut bodies: Vec<Body> = Vec::new();
    // Depth first from the root, numbering a body when its joint is visited: the stack holds
    // (joint, its parent link's body, body_from_parent_link), siblings pushed in reverse so that
    // the first in the file is visited, and numbered, first.
    let below = |link: usize, body: Option<usize>, body_from_link: Isometry3<f64>| {
        children[link]
            .iter()
            .rev()
            .map(move |&j| (j, body, body_from_link))
    };
    let mut stack: Vec<_> = below(root, None, Isometry3::identity()).collect();
    while let Some((j, body, body_from_link)) = stack.pop() {
        let joint = &robot.joints[j];
        let child = link_index[joint.child.link.as_str()];
        let what = format!("joint `{}` origin", joint.name);
        let body_from_joint = body_from_link * pose(what, &joint.origin)?;
        let kind = match joint.joint_type {
            urdf_rs::JointType::Fixed => None,
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                Some(JointKind::Revolute)
            }
            urdf_rs::JointType::Prismatic => Some(JointKind::Prismatic),
            ref other => {
                return Err(DynamicsError::UnsupportedJoint {
                    joint: joint.name.clone(),
                    kind: format!("{other:?}").to_lowercase(),
                });
            }
        };
        let (kind, body_from_joint) = match (kind, lock_of.get(joint.name.as_str())) {
            (Some(kind), Some(&q)) => (None, body_from_joint * displacement(joint, kind, q)?),
            unlocked => (unlocked.0, body_from_joint),
        };
        let link_inertia = inertia(&robot.links[child])?;
        let child_placement = match kind {
            None => {
                if let Some(b) = body {
                    let own = &mut bodies[b].inertia;
                    *own = own.combined(&link_inertia, &body_from_joint);
                }
                (body, body_from_joint)
            }
            Some(kind) => {
                bodies.push(moving_body(
                    joint,
                    kind,
                    body,
                    body_from_joint,
                    link_inertia,
                )?);
                (Some(bodies.len() - 1), Isometry3::identity())
            }
        };
        placement[child] = Some(child_placement);
        stack.extend(below(child, child_placement.0, child_placement.1));
    }

    if let Some(l) = placement.iter().position(Option::is_none) {
        // Not reachable from the root although it has a parent: its ancestors form a cycle.
        return Err(DynamicsError::KinematicLoop {
            link: robot.links[l].name.clone(),
        });
    }
    for b in &bodies {
        if b.inertia.mass == 0.0 {
            return Err(DynamicsError::MasslessBody {
                link: b.link_name.clone(),
            });
        }
    }
    let tool_link =
        link_index
            .get(tool_frame)
            .copied()
            .ok_or_else(|| DynamicsError::UnknownToolFrame {
                name: tool_frame.to_owned(),
            })?;
    let tool = match placement[tool_link] {
        Some((Some(body), body_from_frame)) => Frame {
            name: tool_frame.to_owned(),
            body,
            body_from_frame,
        },
        _ => {
            return Err(DynamicsError::ToolOnRoot {
                name: tool_frame.to_owned(),
            });
        }
    };
    Ok(Model::new(robot.name.clone(), bodies, tool)?.with_locked(locked))
}

/// The joints to hold fixed and where, in file order: those of `locks` (movable, not mimic,
/// finite positions) and every `<mimic>` joint, at `multiplier · q_master + offset` with its
/// master's locked position or 0.
fn locked_joints(
    robot: &urdf_rs::Robot,
    joint_names: &HashMap<&str, usize>,
    locks: &[(String, f64)],
) -> Result<Vec<LockedJoint>, DynamicsError> {
    use urdf_rs::JointType as T;
    let movable =
        |j: &urdf_rs::Joint| matches!(j.joint_type, T::Revolute | T::Continuous | T::Prismatic);
    let mut requested = HashMap::new();
    for (name, q) in locks {
        let joint = joint_names
            .get(name.as_str())
            .map(|&j| &robot.joints[j])
            .ok_or_else(|| DynamicsError::UnknownJoint {
                name: name.clone(),
                what: "a joint to lock".into(),
            })?;
        let refuse = |reason: String| DynamicsError::CannotLock {
            joint: name.clone(),
            reason,
        };
        if !movable(joint) {
            return Err(refuse(
                format!(
                    "it is a {:?} joint, not revolute, continuous or prismatic",
                    joint.joint_type
                )
                .to_lowercase(),
            ));
        }
        if let Some(m) = &joint.mimic {
            return Err(refuse(format!(
                "it mimics `{}`; lock that joint instead",
                m.joint
            )));
        }
        check_finite(format!("lock position of joint `{name}`"), &[*q])?;
        requested.insert(name.as_str(), *q);
    }
    let mut locked = Vec::new();
    for joint in &robot.joints {
        if let Some(m) = &joint.mimic {
            if !joint_names.contains_key(m.joint.as_str()) {
                return Err(DynamicsError::UnknownJoint {
                    name: m.joint.clone(),
                    what: format!("the master of mimic joint `{}`", joint.name),
                });
            }
            if !movable(joint) {
                continue;
            }
            let master = requested.get(m.joint.as_str()).copied();
            let position =
                m.multiplier.unwrap_or(1.0) * master.unwrap_or(0.0) + m.offset.unwrap_or(0.0);
            check_finite(
                format!("mimic joint `{}` position", joint.name),
                &[position],
            )?;
            locked.push(LockedJoint {
                name: joint.name.clone(),
                position,
                reason: LockReason::Mimic {
                    master: m.joint.clone(),
                    master_locked: master.is_some(),
                },
            });
        } else if let Some(&position) = requested.get(joint.name.as_str()) {
            locked.push(LockedJoint {
                name: joint.name.clone(),
                position,
                reason: LockReason::Requested,
            });
        }
    }
    Ok(locked)
}

/// The joint frame's displacement at position `q`: a rotation by `q` about the axis
/// (revolute) or a translation by `q` along it (prismatic).
fn displacement(
    joint: &urdf_rs::Joint,
    kind: JointKind,
    q: f64,
) -> Result<Isometry3<f64>, DynamicsError> {
    let axis = unit_axis(joint)?;
    Ok(match kind {
        JointKind::Revolute => Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&axis, q),
        ),
        JointKind::Prismatic => Isometry3::from_parts(
            Translation3::from(axis.into_inner() * q),
            UnitQuaternion::identity(),
        ),
    })
}

/// The joint's axis, normalised; a non-finite or zero axis is an error.
fn unit_axis(joint: &urdf_rs::Joint) -> Result<Unit<Vector3<f64>>, DynamicsError> {
    check_finite(format!("joint `{}` axis", joint.name), &joint.axis.xyz.0)?;
    Unit::try_new(Vector3::from(joint.axis.xyz.0), 1e-12).ok_or_else(|| DynamicsError::BadAxis {
        joint: joint.name.clone(),
        axis: joint.axis.xyz.0,
    })
}

/// Rejects XML nested deeper than [`MAX_NESTING`]. urdf-rs 0.10 parses the text into a RustyXML
/// tree and converts it with a function that recurses once per level, so a deeply nested
/// document overflows the stack (an abort, not an error). RustyXML's streaming parser builds
/// no tree, and its start and end events are exactly the levels of the tree urdf-rs would
/// build; at the first syntax error urdf-rs stops too, so that error is left for it to report.
fn check_nesting(text: &str) -> Result<(), DynamicsError> {
    let mut parser = xml::Parser::new();
    parser.feed_str(text);
    let mut depth = 0usize;
    for event in parser {
        match event {
            Ok(xml::Event::ElementStart(tag)) => {
                depth += 1;
                if depth > MAX_NESTING {
                    return Err(DynamicsError::NestingTooDeep {
                        element: tag.name,
                        limit: MAX_NESTING,
                    });
                }
            }
            Ok(xml::Event::ElementEnd(_)) => depth = depth.saturating_sub(1),
            Ok(_) => {}
            Err(_) => break,
        }
    }
    Ok(())
}

fn moving_body(
    joint: &urdf_rs::Joint,
    kind: JointKind,
    parent: Option<usize>,
    parent_from_joint: Isometry3<f64>,
    inertia: RigidInertia,
) -> Result<Body, DynamicsError> {
    let axis = unit_axis(joint)?;
    let l = &joint.limit;
    let unlimited = |x: f64| if x == 0.0 { f64::INFINITY } else { x };
    let limits = if joint.joint_type == urdf_rs::JointType::Continuous {
        JointLimits {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            effort: unlimited(l.effort),
            velocity: unlimited(l.velocity),
        }
    } else {
        JointLimits {
            lower: l.lower,
            upper: l.upper,
            effort: l.effort,
            velocity: l.velocity,
        }
    };
    let (friction, damping) = joint
        .dynamics
        .as_ref()
        .map_or((0.0, 0.0), |d| (d.friction, d.damping));
    Ok(Body {
        joint_name: joint.name.clone(),
        link_name: joint.child.link.clone(),
        kind,
        parent,
        parent_from_joint,
        axis,
        limits,
        friction,
        damping,
        inertia,
    })
}

/// The first `<joint name=".." type="..">` whose type the URDF specification does not define, as
/// `(name, type)`; only called once the parser has failed, to name the joint in the error.
fn unknown_joint_type(xml: &str) -> Option<(String, String)> {
    const URDF_TYPES: [&str; 7] = [
        "revolute",
        "continuous",
        "prismatic",
        "fixed",
        "floating",
        "planar",
        "spherical",
    ];
    xml.split("<joint")
        .skip(1)
        .filter(|rest| rest.starts_with(char::is_whitespace))
        .filter_map(|rest| {
            let tag = &rest[..rest.find('>')?];
            Some((attribute(tag, "name")?, attribute(tag, "type")?))
        })
        .find(|(_, kind)| !URDF_TYPES.contains(&kind.as_str()))
}

/// The value of attribute `key` in the text of a start tag (`key="v"` or `key='v'`).
fn attribute(tag: &str, key: &str) -> Option<String> {
    let mut rest = tag;
    while let Some(at) = rest.find(key) {
        let before = rest[..at].chars().next_back();
        let after = rest[at + key.len()..].trim_start();
        rest = &rest[at + key.len()..];
        if !before.is_some_and(char::is_whitespace) {
            continue;
        }
        let Some(value) = after.strip_prefix('=') else {
            continue;
        };
        let value = value.trim_start();
        let quote = value.chars().next().filter(|c| *c == '"' || *c == '\'')?;
        let value = &value[1..];
        return Some(value[..value.find(quote)?].to_owned());
    }
    None
}

/// URDF `<origin xyz rpy>`: `Trans(xyz) · Rz(yaw) Ry(pitch) Rx(roll)`.
fn pose(what: String, p: &urdf_rs::Pose) -> Result<Isometry3<f64>, DynamicsError> {
    check_finite(
        what,
        &[p.xyz[0], p.xyz[1], p.xyz[2], p.rpy[0], p.rpy[1], p.rpy[2]],
    )?;
    Ok(Isometry3::from_parts(
        Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
        UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]),
    ))
}

/// A link's `<inertial>` in the link frame (zero when absent).
fn inertia(link: &urdf_rs::Link) -> Result<RigidInertia, DynamicsError> {
    let what = format!("link `{}` inertial", link.name);
    let inertial = &link.inertial;
    let i = &inertial.inertia;
    let com_frame = pose(what.clone(), &inertial.origin)?;
    let mass = inertial.mass.value;
    check_finite(what, &[mass, i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz])?;
    let in_com_frame = Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    let zero_inertia = in_com_frame == Matrix3::zeros();
    if mass < 0.0 || (mass == 0.0 && !zero_inertia) {
        return Err(DynamicsError::NonPositiveMass {
            what: format!("link `{}`", link.name),
            mass,
        });
    }
    if mass == 0.0 {
        return Ok(RigidInertia::zero());
    }
    check_inertia(&format!("link `{}`", link.name), &in_com_frame, true)?;
    let rot = com_frame.rotation.to_rotation_matrix();
    Ok(RigidInertia {
        mass,
        com: com_frame.translation.vector,
        inertia_about_com: rot.matrix() * in_com_frame * rot.matrix().transpose(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_joint_type_is_found_in_either_quote_style() {
        let xml = r#"<robot name="r"><joint name="a" type="fixed"/>
            <joint  type = 'hinge' name='elbow' ><parent link="x"/></joint></robot>"#;
        assert_eq!(
            unknown_joint_type(xml),
            Some(("elbow".to_owned(), "hinge".to_owned()))
        );
        // `<jointed` is not a joint tag, and `subtype` is not `type`
        let xml = r#"<jointed name="j" type="hinge"/><joint name="k" subtype="x" type="fixed"/>"#;
        assert_eq!(unknown_joint_type(xml), None);
    }
}

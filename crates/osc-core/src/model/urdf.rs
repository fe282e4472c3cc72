//! Models from URDF files (§1.2 of the notes: the kinematic tree, link inertias, rotor
//! inertias and operational frames).
//!
//! Entry points: [`Model::from_urdf_file`], [`Model::from_urdf_str`], their `_with`
//! variants taking [`UrdfOptions`], and the free functions [`load_urdf_file`] /
//! [`load_urdf_str`].
//!
//! The XML is parsed by `urdf-rs` (`read_from_string`; the file is read here with `std::fs`, and
//! neither `package://` paths nor xacro are ever resolved), which checks nothing about the tree;
//! this module builds and validates the tree itself (one root, declared links, one parent per
//! link, no cycle) and maps every problem to [`OscError::Urdf`] naming the source and the
//! offending joint, link or transmission.
//!
//! # What is read
//!
//! * Joints `revolute`, `continuous` (revolute without position limits) and `prismatic`, with
//!   any `<origin xyz rpy>` (R = Rz(yaw) Ry(pitch) Rx(roll), [`Transform::from_xyz_rpy`]) and any
//!   non-zero `<axis>` (normalised). `fixed` joints merge their child link into the nearest
//!   moving ancestor (see below). `floating`, `planar`, `spherical` joints are rejected with an
//!   error naming the joint.
//! * `<mimic>`: a mimicking joint is loaded as an **independent** joint, as Pinocchio and
//!   MuJoCo's URDF import do without their mimic options, so that the joint order and count
//!   match other tools (the Panda's two finger joints are two coordinates). The coupling
//!   q_j = multiplier · q_k + offset is not enforced; [`Model::warnings`] names each such joint
//!   with its leader, multiplier and offset.
//! * `<inertial>`: mass, COM = `origin xyz`, and the tensor rotated into the link frame,
//!   I_link = R I Rᵀ with R from `origin rpy`. Links without `<inertial>` are massless. Inertias
//!   are validated ([`SpatialInertia::from_com`]): non-negative mass and a symmetric positive
//!   semi-definite tensor always; the triangle inequalities of principal moments only with
//!   [`UrdfOptions::require_triangle_inequality`], because the published PUMA 560 data set
//!   violates them. **Rounding repair:** a symmetric tensor whose most negative principal moment
//!   λ_min is a rounding-level violation, |λ_min| ≤ max(10⁻⁶ · tr I, 10⁻⁶ kg·m²) — the
//!   resolution of a file that prints inertias to six decimals; TIAGo's antenna links (mass
//!   10⁻⁶ kg, λ_min = −3.5·10⁻⁸) are the case met in practice — is repaired by setting its
//!   negative principal moments to zero (I = V max(Λ, 0) Vᵀ), and the repair is reported in
//!   [`Model::warnings`]. A larger violation is an error, and
//!   [`UrdfOptions::reject_rounded_inertias`] (set by [`UrdfOptions::strict`]) rejects the
//!   rounding-level ones too.
//! * `<limit>`: see [the limit rules](#joint-limits).
//! * `<dynamics damping friction>` → [`Joint::damping`](super::Joint::damping) and
//!   [`Joint::friction`](super::Joint::friction).
//! * Rotor inertia, Drake's convention: in a `<transmission>`, the `<joint name=…>` element names
//!   the joint, and its `<actuator>` may hold `<drake:rotor_inertia value="J"/>` and
//!   `<drake:gear_ratio value="G"/>` (G defaults to 1 as in Drake). The joint gets the armature
//!   G²·J (added to A_ii). Transmissions without `drake:rotor_inertia` set nothing; one of them
//!   that names a joint not in the file is ignored with a warning (ROS's urdfdom ignores
//!   transmissions; TALOS's one-arm file keeps those of the whole robot), while a rotor inertia
//!   for an unknown joint is an error.
//! * Visuals, collisions, meshes, materials, `<gazebo>` and other tags are ignored; mesh file
//!   names are never resolved. They are removed before the XML reaches urdf-rs, so that an
//!   element osc does not read cannot fail the load for a missing attribute (iCub's and Romeo's
//!   `<texture/>` without `filename`, which ROS's urdfdom accepts). The XML may nest at most
//!   [`MAX_XML_DEPTH`] elements deep (a typed error beyond: a deeper document would exhaust the
//!   parser's stack), must hold exactly one top-level element and no text outside it, names no
//!   link or joint with an empty name, and no link heavier than [`MAX_LINK_MASS`].
//! * Gravity is the default (0, 0, −9.81).
//!
//! # Joint order (the order of q)
//!
//! The single root link is the one link that is no joint's child. Joints are numbered by a
//! depth-first pre-order walk from the root: at every link, the joints having that link as
//! parent are taken in the order they appear in the file, and the whole subtree under a joint
//! is numbered before its next sibling joint. Fixed joints take part in the walk but get no
//! index. For a serial chain this is the chain order from the root to the tip, whatever the
//! order of the `<joint>` elements in the file.
//!
//! # Frames
//!
//! Every link is a named frame (in the same depth-first order, root first). The frame of a
//! link moved by joint i is body i's frame (the URDF joint frame). A link attached through fixed
//! joints is a frame on the nearest moving ancestor body, at the product of the fixed origins;
//! the root link, and links rigidly attached to it, are frames on the fixed base (`body: None`).
//!
//! # Fixed joints
//!
//! The inertia of a link attached by a fixed joint is moved into the frame of its nearest moving
//! ancestor body ([`SpatialInertia::transformed`]) and added to it. Links rigidly attached to the
//! root are part of the fixed base: their mass is dropped (it never moves), so
//! [`Model::total_mass`] counts only the moving links.
//!
//! # Joint limits
//!
//! urdf-rs reads a missing `<limit>` element as lower = upper = effort = velocity = 0. Hence:
//!
//! * a revolute or prismatic joint with lower = upper = 0 **and** effort = 0 **and**
//!   velocity = 0 is taken to have no `<limit>`: no position limit (±∞); a joint with lower =
//!   upper = 0 but a non-zero effort or velocity limit keeps the position limits [0, 0] that
//!   the file states;
//! * effort = 0 or velocity = 0 means "unbounded" (∞), never "cannot move";
//! * `continuous` joints ignore lower and upper (±∞);
//! * with `<robot version="1.2">`, urdf-rs already reads omitted attributes as ±∞.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use quick_xml::events::{BytesStart, Event};
use urdf_rs::JointType;

use super::{JointKind, JointLimits, Model, ModelBuilder};
use crate::spatial::{SpatialInertia, Transform};
use crate::{OscError, Result};

/// The source name used in errors for URDF given as a string.
pub const STRING_SOURCE: &str = "<string>";

/// The largest link mass the loader accepts (kg), the builder's bound ([`super::ModelBuilder`]).
pub use super::MAX_LINK_MASS;

/// The deepest element nesting the loader accepts (a URDF needs about 6 levels).
pub const MAX_XML_DEPTH: usize = 256;

/// Tolerances of the rounding repair of inertia tensors (module docs): relative to the trace
/// and absolute (kg·m²).
const INERTIA_ROUNDING_RELATIVE: f64 = 1e-6;
const INERTIA_ROUNDING_ABSOLUTE: f64 = 1e-6;

/// Options of the URDF loader.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct UrdfOptions {
    /// Also reject a link inertia tensor that is symmetric and positive semi-definite but
    /// violates the triangle inequalities of its principal moments (I_a + I_b ≥ I_c), which no
    /// rigid body can have. Default `false` (accepted), because published data sets do this: the
    /// PUMA 560 link-3 moments of Armstrong, Khatib & Burdick (0.066, 0.0125, 0.086), also in
    /// Corke's set, do, and such a tensor still gives a positive (semi-)definite A(q). Negative
    /// mass, negative principal moments and asymmetric tensors are rejected in any case.
    pub require_triangle_inequality: bool,
    /// Reject an inertia tensor with a rounding-level negative principal moment instead of
    /// repairing it (module docs). Default `false` (repaired, with a warning).
    pub reject_rounded_inertias: bool,
}

impl UrdfOptions {
    /// The strict options: every inertia must pass [`SpatialInertia::from_com`] unchanged
    /// (see [`UrdfOptions::require_triangle_inequality`] and
    /// [`UrdfOptions::reject_rounded_inertias`]).
    pub fn strict() -> Self {
        Self {
            require_triangle_inequality: true,
            reject_rounded_inertias: true,
        }
    }
}

impl Model {
    /// Loads a model from a URDF file with the default options. Errors name the file.
    /// See the [module documentation](super::urdf) for what is read and the rules.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Model> {
        load_urdf_file(path, &UrdfOptions::default())
    }

    /// Loads a model from a URDF file with `options`. Errors name the file.
    pub fn from_urdf_file_with(path: impl AsRef<Path>, options: &UrdfOptions) -> Result<Model> {
        load_urdf_file(path, options)
    }

    /// Loads a model from URDF text with the default options. Errors use the source
    /// name `<string>`.
    pub fn from_urdf_str(xml: &str) -> Result<Model> {
        load_urdf_str(xml, STRING_SOURCE, &UrdfOptions::default())
    }

    /// Loads a model from URDF text with `options`. Errors use the source name `<string>`.
    pub fn from_urdf_str_with(xml: &str, options: &UrdfOptions) -> Result<Model> {
        load_urdf_str(xml, STRING_SOURCE, options)
    }
}

/// Reads `path` (with `std::fs`, never resolving `package://` or running xacro) and builds its
/// model; errors name the file.
pub fn load_urdf_file(path: impl AsRef<Path>, options: &UrdfOptions) -> Result<Model> {
    let path = path.as_ref();
    let source_name = path.display().to_string();
    let xml = std::fs::read_to_string(path).map_err(|e| OscError::Urdf {
        source_name: source_name.clone(),
        message: format!("cannot read the file: {e}"),
    })?;
    load_urdf_str(&xml, &source_name, options)
}

/// Builds the model described by the URDF text `xml`; `source_name` (a file name, or
/// [`STRING_SOURCE`]) is used in error messages. See the [module documentation](self) for the
/// joint order, frames, fixed-joint merging, limits and rotor inertias.
pub fn load_urdf_str(xml: &str, source_name: &str, options: &UrdfOptions) -> Result<Model> {
    let fail = |message: String| OscError::Urdf {
        source_name: source_name.to_string(),
        message,
    };
    let kept = strip_unused_elements(xml).map_err(fail)?;
    let robot =
        urdf_rs::read_from_string(&kept).map_err(|e| fail(format!("cannot parse the XML: {e}")))?;
    let transmissions = parse_transmissions(xml).map_err(fail)?;
    build(&robot, &transmissions, options).map_err(fail)
}

/// Rotor data found in one `<transmission>` element.
#[derive(Debug, Clone, PartialEq)]
struct TransmissionSpec {
    name: String,
    joint: Option<String>,
    rotor_inertia: Option<f64>,
    gear_ratio: Option<f64>,
}

/// The resolved tree over the links (by index in the file).
struct Tree {
    /// Joint indices having link l as parent, in file order.
    children: Vec<Vec<usize>>,
    /// (parent link, child link) of each joint, by index in the file.
    joint_links: Vec<(usize, usize)>,
    root: usize,
}

/// Builds the model from the parsed robot; errors are messages naming the element.
fn build(
    robot: &urdf_rs::Robot,
    transmissions: &[TransmissionSpec],
    options: &UrdfOptions,
) -> std::result::Result<Model, String> {
    for joint in &robot.joints {
        check_joint_supported(joint)?;
    }
    let tree = resolve_tree(robot)?;
    let mut builder = ModelBuilder::new(robot.name.clone());
    for warning in robot.joints.iter().filter_map(mimic_warning) {
        builder.add_warning(warning);
    }

    // Depth-first pre-order walk; the stack holds joints still to visit, the next one on top.
    // Every link is given its attachment: the body it is rigid with and its pose in that body.
    let mut attachment: Vec<Option<(Option<usize>, Transform)>> = vec![None; robot.links.len()];
    let mut body_of_joint: HashMap<&str, Option<usize>> = HashMap::new();
    attachment[tree.root] = Some((None, Transform::identity()));
    let root_pose = Transform::identity();
    attach_link(
        &mut builder,
        robot,
        options,
        tree.root,
        None,
        root_pose,
        false,
    )?;
    let mut stack: Vec<usize> = tree.children[tree.root].iter().rev().copied().collect();
    while let Some(j) = stack.pop() {
        let joint = &robot.joints[j];
        let (parent_link, child_link) = tree.joint_links[j];
        let (parent_body, parent_pose) = attachment[parent_link]
            .ok_or_else(|| format!("joint `{}`: internal error, parent not placed", joint.name))?;
        let origin = joint_origin(joint)?;
        let placement = parent_pose * origin;
        let (body, pose, moved_by_joint) = match joint.joint_type {
            JointType::Fixed => {
                body_of_joint.insert(joint.name.as_str(), None);
                (parent_body, placement, false)
            }
            _ => {
                let body = add_moving_joint(
                    &mut builder,
                    &robot.links[child_link],
                    options,
                    joint,
                    parent_body,
                    placement,
                )?;
                body_of_joint.insert(joint.name.as_str(), Some(body));
                (Some(body), Transform::identity(), true)
            }
        };
        attachment[child_link] = Some((body, pose));
        attach_link(
            &mut builder,
            robot,
            options,
            child_link,
            body,
            pose,
            moved_by_joint,
        )?;
        stack.extend(tree.children[child_link].iter().rev().copied());
    }

    apply_transmissions(&mut builder, transmissions, &body_of_joint)?;
    builder.build().map_err(|e| model_message(&e))
}

/// Rejects joint kinds and features osc does not model.
fn check_joint_supported(joint: &urdf_rs::Joint) -> std::result::Result<(), String> {
    let unsupported = match joint.joint_type {
        JointType::Floating => Some("floating"),
        JointType::Planar => Some("planar"),
        JointType::Spherical => Some("spherical"),
        _ => None,
    };
    if let Some(kind) = unsupported {
        return Err(format!(
            "joint `{}` is of type `{kind}`, which is not supported (only revolute, continuous, \
             prismatic and fixed joints are)",
            joint.name
        ));
    }
    Ok(())
}

/// The warning for a `<mimic>` joint loaded as an independent joint.
fn mimic_warning(joint: &urdf_rs::Joint) -> Option<String> {
    joint.mimic.as_ref().map(|mimic| {
        format!(
            "joint `{}` mimics joint `{}` (multiplier {}, offset {}): loaded as an independent \
             joint, the coupling is not enforced",
            joint.name,
            mimic.joint,
            mimic.multiplier.unwrap_or(1.0),
            mimic.offset.unwrap_or(0.0)
        )
    })
}

/// `xml` without the elements osc never reads — `<visual>`, `<collision>` and `<gazebo>`
/// anywhere, `<material>` directly under `<robot>` — so that their contents cannot fail the
/// parse; rejects a nesting deeper than [`MAX_XML_DEPTH`]. One linear pass.
fn strip_unused_elements(xml: &str) -> std::result::Result<std::borrow::Cow<'_, str>, String> {
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut depth = 0usize;
    // (depth at which the skipped element opened, byte offset where it starts)
    let mut skipping: Option<(usize, usize)> = None;
    let mut removed: Vec<(usize, usize)> = Vec::new();
    let mut roots = 0usize;
    loop {
        let start = usize::try_from(reader.buffer_position()).unwrap_or(usize::MAX);
        let event = reader
            .read_event()
            .map_err(|e| format!("cannot parse the XML: {e}"))?;
        let end = usize::try_from(reader.buffer_position()).unwrap_or(usize::MAX);
        let unused = |name: &[u8], depth: usize| {
            matches!(name, b"visual" | b"collision" | b"gazebo")
                || (name == b"material" && depth == 1)
        };
        match &event {
            Event::Start(_) | Event::Empty(_) if depth == 0 => {
                roots += 1;
                if roots > 1 {
                    return Err(
                        "the XML has a second top-level element after `<robot>` (one robot per \
                         file)"
                            .into(),
                    );
                }
            }
            Event::Text(t) if depth == 0 && t.iter().any(|b| !b.is_ascii_whitespace()) => {
                return Err("the XML has text outside the `<robot>` element".into());
            }
            _ => {}
        }
        match event {
            Event::Start(e) => {
                if skipping.is_none() && unused(e.name().as_ref(), depth) {
                    skipping = Some((depth, start));
                }
                depth += 1;
                if depth > MAX_XML_DEPTH {
                    return Err(format!(
                        "the XML nests elements more than {MAX_XML_DEPTH} levels deep"
                    ));
                }
            }
            Event::Empty(e) => {
                if skipping.is_none() && unused(e.name().as_ref(), depth) {
                    removed.push((start, end));
                }
            }
            Event::End(_) => {
                depth = depth.saturating_sub(1);
                if let Some((d, from)) = skipping
                    && d == depth
                {
                    removed.push((from, end));
                    skipping = None;
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if removed.is_empty() {
        return Ok(std::borrow::Cow::Borrowed(xml));
    }
    let mut kept = String::with_capacity(xml.len());
    let mut at = 0;
    for (from, to) in removed {
        kept.push_str(xml.get(at..from).unwrap_or_default());
        at = to;
    }
    kept.push_str(xml.get(at..).unwrap_or_default());
    Ok(std::borrow::Cow::Owned(kept))
}

/// Index of a link known to exist (checked by [`resolve_tree`]).
fn link_index(robot: &urdf_rs::Robot, name: &str) -> usize {
    robot
        .links
        .iter()
        .position(|l| l.name == name)
        .unwrap_or_default()
}

/// Checks names and links, finds the root, and rejects several roots, several parents and
/// cycles.
fn resolve_tree(robot: &urdf_rs::Robot) -> std::result::Result<Tree, String> {
    if robot.links.is_empty() {
        return Err("the robot has no links".into());
    }
    if let Some(i) = robot.links.iter().position(|l| l.name.trim().is_empty()) {
        return Err(format!(
            "link {} (in file order, from 1) has an empty name",
            i + 1
        ));
    }
    if let Some(j) = robot.joints.iter().position(|j| j.name.trim().is_empty()) {
        return Err(format!(
            "joint {} (in file order, from 1) has an empty name",
            j + 1
        ));
    }
    let mut links: HashMap<&str, usize> = HashMap::new();
    for (i, link) in robot.links.iter().enumerate() {
        if links.insert(link.name.as_str(), i).is_some() {
            return Err(format!("link `{}` is declared twice", link.name));
        }
    }
    let mut joint_names: HashMap<&str, usize> = HashMap::new();
    for (j, joint) in robot.joints.iter().enumerate() {
        if joint_names.insert(joint.name.as_str(), j).is_some() {
            return Err(format!("joint `{}` is declared twice", joint.name));
        }
    }
    let n = robot.links.len();
    let mut parent_joint: Vec<Option<usize>> = vec![None; n];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut joint_links = Vec::with_capacity(robot.joints.len());
    for (j, joint) in robot.joints.iter().enumerate() {
        let parent = *links.get(joint.parent.link.as_str()).ok_or_else(|| {
            format!(
                "joint `{}`: parent link `{}` is not declared",
                joint.name, joint.parent.link
            )
        })?;
        let child = *links.get(joint.child.link.as_str()).ok_or_else(|| {
            format!(
                "joint `{}`: child link `{}` is not declared",
                joint.name, joint.child.link
            )
        })?;
        if let Some(other) = parent_joint[child] {
            return Err(format!(
                "link `{}` has two parent joints, `{}` and `{}`",
                joint.child.link, robot.joints[other].name, joint.name
            ));
        }
        parent_joint[child] = Some(j);
        children[parent].push(j);
        joint_links.push((parent, child));
    }
    let roots: Vec<usize> = (0..n).filter(|&l| parent_joint[l].is_none()).collect();
    let root = match roots.as_slice() {
        [root] => *root,
        [] => return Err(cycle_message(robot, &parent_joint, 0)),
        several => {
            let names: Vec<String> = several
                .iter()
                .map(|&l| format!("`{}`", robot.links[l].name))
                .collect();
            return Err(format!(
                "several root links (links that are no joint's child): {}",
                names.join(", ")
            ));
        }
    };
    // With one parent per link and a single root, a link unreachable from the root lies on or
    // below a cycle.
    let mut reached = vec![false; n];
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        reached[l] = true;
        for &j in &children[l] {
            stack.push(joint_links[j].1);
        }
    }
    if let Some(l) = reached.iter().position(|r| !r) {
        return Err(cycle_message(robot, &parent_joint, l));
    }
    Ok(Tree {
        children,
        joint_links,
        root,
    })
}

/// Follows parent joints from link `start` until a link repeats and names the joints of the
/// cycle. Every link on the way has a parent joint (no root is reachable upwards).
fn cycle_message(robot: &urdf_rs::Robot, parent_joint: &[Option<usize>], start: usize) -> String {
    let mut seen = vec![false; parent_joint.len()];
    let mut link = start;
    while !seen[link] {
        seen[link] = true;
        match parent_joint[link] {
            Some(j) => link = link_index(robot, &robot.joints[j].parent.link),
            None => break,
        }
    }
    // `link` is on the cycle: walk it once more collecting the joints.
    let mut joints = Vec::new();
    let first = link;
    while let Some(j) = parent_joint[link] {
        joints.push(format!("`{}`", robot.joints[j].name));
        link = link_index(robot, &robot.joints[j].parent.link);
        if link == first || joints.len() > parent_joint.len() {
            break;
        }
    }
    joints.reverse();
    format!(
        "the joints {} form a cycle (through link `{}`)",
        joints.join(", "),
        robot.links[first].name
    )
}

/// The joint origin T_parent,joint, checked finite.
fn joint_origin(joint: &urdf_rs::Joint) -> std::result::Result<Transform, String> {
    let (xyz, rpy) = (joint.origin.xyz.0, joint.origin.rpy.0);
    if xyz.iter().chain(rpy.iter()).any(|v| !v.is_finite()) {
        return Err(format!("joint `{}`: non-finite origin", joint.name));
    }
    Ok(Transform::from_xyz_rpy(xyz, rpy))
}

/// Adds a revolute, continuous or prismatic joint with its child link's inertia, limits and
/// friction; returns the body index.
fn add_moving_joint(
    builder: &mut ModelBuilder,
    child: &urdf_rs::Link,
    options: &UrdfOptions,
    joint: &urdf_rs::Joint,
    parent_body: Option<usize>,
    placement: Transform,
) -> std::result::Result<usize, String> {
    let name = &joint.name;
    let kind = match joint.joint_type {
        JointType::Prismatic => JointKind::Prismatic,
        _ => JointKind::Revolute,
    };
    let axis = Vector3::from(joint.axis.xyz.0);
    let norm = axis.norm();
    if !norm.is_finite() || norm < 1e-12 {
        return Err(format!(
            "joint `{name}`: axis ({} {} {}) is zero or not finite",
            axis.x, axis.y, axis.z
        ));
    }
    let inertia = link_inertia(child, options, builder)?;
    let body = builder
        .add_joint(
            name.clone(),
            kind,
            parent_body,
            placement,
            axis / norm,
            inertia,
        )
        .map_err(|e| joint_message(name, &e))?;
    builder
        .set_limits(body, joint_limits(joint))
        .map_err(|e| joint_message(name, &e))?;
    if let Some(dynamics) = &joint.dynamics {
        builder
            .set_friction(body, dynamics.damping, dynamics.friction)
            .map_err(|e| joint_message(name, &e))?;
    }
    Ok(body)
}

/// Adds the frame of link `link` and, for a link attached by a fixed joint, merges its inertia
/// into `body` (dropped when `body` is the fixed base). The inertia of a link moved by its own
/// joint was given with the joint.
fn attach_link(
    builder: &mut ModelBuilder,
    robot: &urdf_rs::Robot,
    options: &UrdfOptions,
    link: usize,
    body: Option<usize>,
    pose: Transform,
    moved_by_joint: bool,
) -> std::result::Result<(), String> {
    let l = &robot.links[link];
    if !moved_by_joint {
        // Validated even when it is dropped on the fixed base.
        let inertia = link_inertia(l, options, builder)?;
        if let Some(b) = body {
            builder
                .add_inertia(b, inertia.transformed(&pose))
                .map_err(|e| format!("link `{}`: {}", l.name, model_message(&e)))?;
        }
    }
    builder
        .add_frame(l.name.clone(), body, pose)
        .map_err(|e| format!("link `{}`: {}", l.name, model_message(&e)))
}

/// The link inertia in the link frame: COM = origin xyz, tensor R I Rᵀ with R from origin rpy,
/// validated by [`SpatialInertia::from_com`] (its triangle-inequality check only when
/// `options` require it).
fn link_inertia(
    link: &urdf_rs::Link,
    options: &UrdfOptions,
    builder: &mut ModelBuilder,
) -> std::result::Result<SpatialInertia, String> {
    let inertial = &link.inertial;
    let i = &inertial.inertia;
    let tensor = Matrix3::new(
        i.ixx, i.ixy, i.ixz, //
        i.ixy, i.iyy, i.iyz, //
        i.ixz, i.iyz, i.izz,
    );
    let (xyz, rpy) = (inertial.origin.xyz.0, inertial.origin.rpy.0);
    if xyz.iter().chain(rpy.iter()).any(|v| !v.is_finite()) {
        return Err(format!("link `{}`: non-finite inertial origin", link.name));
    }
    let frame = Transform::from_xyz_rpy(xyz, rpy);
    let mass = inertial.mass.value;
    if mass.is_finite() && mass > MAX_LINK_MASS {
        return Err(format!(
            "link `{}`: mass {mass:e} kg is not a plausible link mass (at most {MAX_LINK_MASS:e} \
             kg: beyond it A(q) loses every digit of the lighter links)",
            link.name
        ));
    }
    let tensor = match rounding_repair(&tensor) {
        Some((repaired, before, after)) if mass.is_finite() && mass >= 0.0 => {
            if options.reject_rounded_inertias {
                return Err(format!(
                    "link `{}`: inertia tensor with principal moments ({:.6e}, {:.6e}, {:.6e}) is \
                     not positive semi-definite (a rounding-level violation, which \
                     UrdfOptions::reject_rounded_inertias = false repairs)",
                    link.name, before[0], before[1], before[2]
                ));
            }
            builder.add_warning(format!(
                "link `{}`: inertia tensor with principal moments ({:.6e}, {:.6e}, {:.6e}) \
                 repaired to ({:.6e}, {:.6e}, {:.6e}) (a rounding-level violation of positive \
                 semi-definiteness)",
                link.name, before[0], before[1], before[2], after[0], after[1], after[2]
            ));
            repaired
        }
        _ => tensor,
    };
    let rotated = frame.rotation * tensor * frame.rotation.transpose();
    match SpatialInertia::from_com(mass, frame.translation, rotated) {
        Ok(inertia) => Ok(inertia),
        Err(e) => {
            let only_triangle =
                mass.is_finite() && mass >= 0.0 && is_symmetric_positive_semidefinite(&tensor);
            if only_triangle && !options.require_triangle_inequality {
                let sym = (rotated + rotated.transpose()) * 0.5;
                return Ok(SpatialInertia::from_com_unchecked(
                    mass,
                    frame.translation,
                    sym,
                ));
            }
            let hint = if only_triangle {
                " (it violates only the triangle inequality of principal moments, which \
                 UrdfOptions::require_triangle_inequality = false accepts)"
            } else {
                ""
            };
            Err(format!("link `{}`: {}{hint}", link.name, model_message(&e)))
        }
    }
}

/// For a finite symmetric tensor with a negative principal moment within the rounding
/// tolerance (module docs) but beyond [`SpatialInertia::from_com`]'s own (−1e-9 relative):
/// the tensor with its negative principal moments set to zero, and the principal moments
/// before and after. `None` for any other tensor.
fn rounding_repair(tensor: &Matrix3<f64>) -> Option<(Matrix3<f64>, [f64; 3], [f64; 3])> {
    if tensor.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let scale = tensor.amax().max(1e-300);
    if (tensor - tensor.transpose()).amax() > 1e-9 * scale {
        return None;
    }
    let sym = (tensor + tensor.transpose()) * 0.5;
    let eigen = crate::eigen::symmetric_eigen("inertia", &sym).ok()?;
    let lowest = eigen.eigenvalues.min();
    let trace = sym.trace().abs();
    let tolerance = (INERTIA_ROUNDING_RELATIVE * trace).max(INERTIA_ROUNDING_ABSOLUTE);
    if lowest >= -1e-9 * scale || lowest < -tolerance {
        return None;
    }
    let before = [
        eigen.eigenvalues[0],
        eigen.eigenvalues[1],
        eigen.eigenvalues[2],
    ];
    let clipped = eigen.eigenvalues.map(|v| v.max(0.0));
    let repaired =
        eigen.eigenvectors * Matrix3::from_diagonal(&clipped) * eigen.eigenvectors.transpose();
    let repaired = (repaired + repaired.transpose()) * 0.5;
    Some((repaired, before, [clipped[0], clipped[1], clipped[2]]))
}

/// Symmetric to 1e-9 relative and no principal moment below −1e-9 relative (the tolerances of
/// [`SpatialInertia::from_com`]).
fn is_symmetric_positive_semidefinite(tensor: &Matrix3<f64>) -> bool {
    if tensor.iter().any(|v| !v.is_finite()) {
        return false;
    }
    let scale = tensor.amax().max(1e-300);
    if (tensor - tensor.transpose()).amax() > 1e-9 * scale {
        return false;
    }
    let sym = (tensor + tensor.transpose()) * 0.5;
    sym.symmetric_eigenvalues()
        .iter()
        .all(|&e| e >= -1e-9 * scale)
}

/// Joint limits by the rules of the module documentation.
fn joint_limits(joint: &urdf_rs::Joint) -> JointLimits {
    let l = &joint.limit;
    let unbounded_if_zero = |v: f64| if v == 0.0 { f64::INFINITY } else { v };
    let no_limit_element = l.lower == 0.0 && l.upper == 0.0 && l.effort == 0.0 && l.velocity == 0.0;
    let (lower, upper) = if joint.joint_type == JointType::Continuous || no_limit_element {
        (f64::NEG_INFINITY, f64::INFINITY)
    } else {
        (l.lower, l.upper)
    };
    JointLimits {
        lower,
        upper,
        velocity: unbounded_if_zero(l.velocity),
        effort: unbounded_if_zero(l.effort),
    }
}

/// Sets the armature G² J of every joint named by a transmission with a rotor inertia.
fn apply_transmissions(
    builder: &mut ModelBuilder,
    transmissions: &[TransmissionSpec],
    body_of_joint: &HashMap<&str, Option<usize>>,
) -> std::result::Result<(), String> {
    let mut rotor_set_by: HashMap<usize, &str> = HashMap::new();
    for t in transmissions {
        let Some(joint) = &t.joint else {
            if t.rotor_inertia.is_some() || t.gear_ratio.is_some() {
                return Err(format!("transmission `{}` names no joint", t.name));
            }
            continue;
        };
        let Some(&body) = body_of_joint.get(joint.as_str()) else {
            let message = format!(
                "transmission `{}` names joint `{joint}`, which is not in the file",
                t.name
            );
            if t.rotor_inertia.is_some() || t.gear_ratio.is_some() {
                return Err(message);
            }
            builder.add_warning(format!("{message}: ignored"));
            continue;
        };
        let Some(rotor_inertia) = t.rotor_inertia else {
            continue;
        };
        let Some(body) = body else {
            return Err(format!(
                "transmission `{}` gives a rotor inertia to the fixed joint `{joint}`",
                t.name
            ));
        };
        if let Some(other) = rotor_set_by.insert(body, t.name.as_str()) {
            return Err(format!(
                "joint `{joint}` gets a rotor inertia from two transmissions, `{other}` and `{}`",
                t.name
            ));
        }
        let gear_ratio = t.gear_ratio.unwrap_or(1.0);
        builder
            .set_rotor(body, rotor_inertia, gear_ratio)
            .map_err(|e| {
                format!(
                    "transmission `{}` (joint `{joint}`): {}",
                    t.name,
                    model_message(&e)
                )
            })?;
    }
    Ok(())
}

/// Reads every `<transmission>` element of the raw XML: its name, the `name` of its `<joint>`
/// child, and `drake:rotor_inertia` / `drake:gear_ratio` values inside its `<actuator>`.
fn parse_transmissions(xml: &str) -> std::result::Result<Vec<TransmissionSpec>, String> {
    let mut reader = quick_xml::Reader::from_str(xml);
    reader.config_mut().expand_empty_elements = true;
    let mut path: Vec<Vec<u8>> = Vec::new();
    let mut current: Option<TransmissionSpec> = None;
    let mut found = Vec::new();
    loop {
        let event = reader
            .read_event()
            .map_err(|e| format!("cannot parse the XML: {e}"))?;
        match event {
            Event::Start(e) => {
                let tag = e.name().as_ref().to_vec();
                let parent = path.last().map(Vec::as_slice);
                let in_actuator = path.iter().any(|p| p == b"actuator");
                match (tag.as_slice(), current.as_mut()) {
                    (b"transmission", None) => {
                        current = Some(TransmissionSpec {
                            name: attribute(&reader, &e, "name")?.unwrap_or_default(),
                            joint: None,
                            rotor_inertia: None,
                            gear_ratio: None,
                        });
                    }
                    (b"joint", Some(t)) if parent == Some(b"transmission") => {
                        t.joint = attribute(&reader, &e, "name")?;
                    }
                    (b"drake:rotor_inertia", Some(t)) if in_actuator => {
                        t.rotor_inertia = Some(number_attribute(&reader, &e, t, "rotor_inertia")?);
                    }
                    (b"drake:gear_ratio", Some(t)) if in_actuator => {
                        t.gear_ratio = Some(number_attribute(&reader, &e, t, "gear_ratio")?);
                    }
                    _ => {}
                }
                path.push(tag);
            }
            Event::End(e) => {
                path.pop();
                if e.name().as_ref() == b"transmission"
                    && !path.iter().any(|p| p == b"transmission")
                    && let Some(t) = current.take()
                {
                    found.push(t);
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    Ok(found)
}

/// The unescaped value of attribute `name`, if present.
fn attribute(
    reader: &quick_xml::Reader<&[u8]>,
    e: &BytesStart<'_>,
    name: &str,
) -> std::result::Result<Option<String>, String> {
    let attr = e
        .try_get_attribute(name)
        .map_err(|err| format!("cannot parse the XML: {err}"))?;
    attr.map(|a| {
        a.decode_and_unescape_value(reader.decoder())
            .map(|v| v.into_owned())
            .map_err(|err| format!("cannot parse the XML: {err}"))
    })
    .transpose()
}

/// The finite number in the `value` attribute of a Drake rotor tag.
fn number_attribute(
    reader: &quick_xml::Reader<&[u8]>,
    e: &BytesStart<'_>,
    t: &TransmissionSpec,
    what: &str,
) -> std::result::Result<f64, String> {
    let text = attribute(reader, e, "value")?
        .ok_or_else(|| format!("transmission `{}`: drake:{what} has no value", t.name))?;
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!(
            "transmission `{}`: drake:{what} value `{text}` is not a finite number",
            t.name
        )),
    }
}

/// "joint `name`: …" for a builder error about joint `name`, which may already start so.
fn joint_message(name: &str, e: &OscError) -> String {
    let message = model_message(e);
    let prefix = format!("joint `{name}`: ");
    match message.strip_prefix(&prefix) {
        Some(rest) => format!("{prefix}{rest}"),
        None => format!("{prefix}{message}"),
    }
}

/// The message of an [`OscError`] without the "invalid model:" prefix.
fn model_message(e: &OscError) -> String {
    match e {
        OscError::InvalidModel(m) => m.clone(),
        other => other.to_string(),
    }
}

//! Tests of the URDF loader (`osc_core::model::urdf`).
//!
//! * Every `models/*.urdf` loads, with the expected dof, joint names (in q order) and frames.
//! * `branching_test.urdf`: total mass, the inertia of the bodies that absorb fixed links
//!   (computed by hand here), and A(q), g(q) and the frame poses against the same tree built by
//!   hand with `ModelBuilder`, the fixed links kept as separate bodies on joints locked at 0.
//! * The documented joint-order and limit rules, on inline URDF.
//! * Rotor inertia from Drake-style `<transmission>` tags: A_ii(with) − A_ii(without) = G²J.
//! * Error cases from inline URDF: each asserts the `OscError::Urdf` variant and that the
//!   message names the offending element.

mod support;

use std::collections::BTreeSet;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
use std::path::PathBuf;

use nalgebra::{DMatrix, Matrix3, Rotation3, Vector3};
use osc_core::OscError;
use osc_core::dynamics::{gravity_torques, mass_matrix};
use osc_core::kinematics::forward_kinematics;
use osc_core::model::urdf::UrdfOptions;
use osc_core::model::{JointKind, Model, ModelBuilder};
use osc_core::spatial::{SpatialInertia, Transform};
use support::dynamics::mass_matrix_of;
use support::model_files::{load_model_file, model_path, models_dir};
use support::puma560;
use support::rng::{UniformSource, XorShift64Star};

fn read_model_text(name: &str) -> String {
    std::fs::read_to_string(model_path(name)).unwrap()
}

/// URDF's R = Rz(yaw) Ry(pitch) Rx(roll), from nalgebra's own Euler-angle constructor
/// (independent of `Transform::from_xyz_rpy`).
fn rpy(r: f64, p: f64, y: f64) -> Matrix3<f64> {
    Rotation3::from_euler_angles(r, p, y).into_inner()
}

fn pose(xyz: [f64; 3], r: [f64; 3]) -> Transform {
    Transform::new(rpy(r[0], r[1], r[2]), Vector3::from(xyz))
}

/// [a]×[a]×ᵀ = |a|² 1 − a aᵀ (parallel-axis term).
fn parallel_axis(c: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::identity() * c.norm_squared() - c * c.transpose()
}

fn sym(ixx: f64, ixy: f64, ixz: f64, iyy: f64, iyz: f64, izz: f64) -> Matrix3<f64> {
    Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz)
}

// ---------------------------------------------------------------------------------------------
// Every model file
// ---------------------------------------------------------------------------------------------

/// Expected (dof, joint names in q order, link frames) of each file in models/, from
/// models/README.md.
fn expectations(file: &str) -> Option<(Vec<String>, Vec<String>)> {
    let seq = |prefix: &str, range: std::ops::RangeInclusive<usize>| -> Vec<String> {
        range.map(|i| format!("{prefix}{i}")).collect()
    };
    let list = |names: &[&str]| -> Vec<String> { names.iter().map(|s| s.to_string()).collect() };
    let chain_frames = |n: usize, ee: &str| -> Vec<String> {
        let mut f = vec!["base_link".to_string()];
        f.extend(seq("link", 1..=n));
        f.push(ee.to_string());
        f
    };
    Some(match file {
        "puma560_akb.urdf" | "puma560_corke.urdf" => (seq("j", 1..=6), chain_frames(6, "flange")),
        "planar_3r.urdf" | "macro_mini.urdf" => (seq("j", 1..=3), chain_frames(3, "ee")),
        "rp_manipulator.urdf" => (seq("j", 1..=2), chain_frames(2, "ee")),
        "puma560_gantry.urdf" => {
            let mut joints = list(&["gantry_x", "gantry_y"]);
            joints.extend(seq("j", 1..=6));
            let mut f = list(&["base_link", "carriage_x", "carriage_y", "puma_base_link"]);
            f.extend(seq("link", 1..=6));
            f.push("flange".into());
            (joints, f)
        }
        "panda.urdf" => {
            let mut f = seq("panda_link", 0..=7);
            f.extend(list(&[
                "flange",
                "panda_hand",
                "panda_leftfinger",
                "panda_rightfinger",
                "hand_tcp",
            ]));
            (seq("panda_joint", 1..=7), f)
        }
        "panda_nohand.urdf" => {
            let mut f = seq("panda_link", 0..=7);
            f.extend(list(&["flange", "hand_tcp"]));
            (seq("panda_joint", 1..=7), f)
        }
        "ur5.urdf" => (
            list(&[
                "shoulder_pan_joint",
                "shoulder_lift_joint",
                "elbow_joint",
                "wrist_1_joint",
                "wrist_2_joint",
                "wrist_3_joint",
            ]),
            list(&[
                "base_link",
                "shoulder_link",
                "upper_arm_link",
                "forearm_link",
                "wrist_1_link",
                "wrist_2_link",
                "wrist_3_link",
                "flange",
                "tool0",
            ]),
        ),
        "branching_test.urdf" => (
            list(&[
                "torso_joint",
                "l_shoulder_joint",
                "l_elbow_joint",
                "r_shoulder_joint",
                "r_elbow_joint",
            ]),
            list(&[
                "world",
                "torso",
                "head",
                "l_upper_arm",
                "l_forearm",
                "l_tool",
                "r_upper_arm",
                "r_forearm",
                "r_gripper",
            ]),
        ),
        _ => return None,
    })
}

/// Files whose published inertial data violate the triangle inequality of principal moments
/// (the PUMA link-3 moments (0.066, 0.0125, 0.086) of AKB, also in Corke's set): they load with
/// the default options, and the strict options reject them with an error naming the link.
const NON_PHYSICAL: [(&str, &str); 3] = [
    ("puma560_akb.urdf", "`link3`"),
    ("puma560_corke.urdf", "`link3`"),
    ("puma560_gantry.urdf", "`link3`"),
];

#[test]
fn every_model_file_loads_with_the_expected_joints_and_frames() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(models_dir())
        .expect("models/ directory")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "urdf"))
        .collect();
    files.sort();
    assert!(
        files.len() >= 10,
        "expected the ten model files, found {files:?}"
    );
    for path in &files {
        let file = path.file_name().unwrap().to_str().unwrap();
        let (joints, frames) = expectations(file)
            .unwrap_or_else(|| panic!("no expectations for {file}: add them to this test"));
        let model = Model::from_urdf_file(path).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!(model.dof(), joints.len(), "{file}");
        assert_eq!(model.joint_names().collect::<Vec<_>>(), joints, "{file}");
        let got: BTreeSet<&str> = model.frame_names().collect();
        let want: BTreeSet<&str> = frames.iter().map(String::as_str).collect();
        assert_eq!(got, want, "{file}: frames");
        assert_eq!(
            model.frames().len(),
            frames.len(),
            "{file}: duplicate frames"
        );
        // Parents come before children, and the first frame is the root link on the base.
        assert!(model.frames()[0].body.is_none(), "{file}");
        assert_eq!(model.frames()[0].name, frames[0], "{file}: root frame");

        let strict = Model::from_urdf_file_with(path, &UrdfOptions::strict());
        match NON_PHYSICAL.iter().find(|(f, _)| *f == file) {
            Some((_, link)) => match strict {
                Err(OscError::Urdf {
                    source_name,
                    message,
                }) => {
                    assert!(source_name.ends_with(file), "{source_name}");
                    assert!(message.contains(link), "{file}: {message}");
                }
                other => panic!("{file}: strict load should fail, got {other:?}"),
            },
            None => assert_eq!(strict.unwrap(), model, "{file}"),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// branching_test.urdf
// ---------------------------------------------------------------------------------------------

/// The link inertias of branching_test.urdf, as written in the file (mass, COM, inertial rpy,
/// tensor about the COM in the rotated axes).
struct Inertial {
    mass: f64,
    com: [f64; 3],
    rpy: [f64; 3],
    tensor: Matrix3<f64>,
}

impl Inertial {
    /// In the link frame: the tensor turned into the link axes, R I Rᵀ.
    fn spatial(&self) -> SpatialInertia {
        let r = rpy(self.rpy[0], self.rpy[1], self.rpy[2]);
        SpatialInertia::from_com(
            self.mass,
            Vector3::from(self.com),
            r * self.tensor * r.transpose(),
        )
        .unwrap()
    }
}

fn torso() -> Inertial {
    Inertial {
        mass: 10.0,
        com: [0.01, 0.0, 0.2],
        rpy: [0.0; 3],
        tensor: sym(0.4, 0.002, -0.01, 0.35, 0.0, 0.12),
    }
}
fn head() -> Inertial {
    Inertial {
        mass: 2.0,
        com: [0.02, 0.0, 0.08],
        rpy: [0.1, 0.0, 0.0],
        tensor: sym(0.012, 0.0, 0.0, 0.011, 0.0, 0.009),
    }
}
fn l_forearm() -> Inertial {
    Inertial {
        mass: 1.2,
        com: [0.0, 0.0, -0.12],
        rpy: [0.0; 3],
        tensor: sym(0.006, 0.0, 0.0003, 0.0062, 0.0, 0.0011),
    }
}
fn r_upper_arm() -> Inertial {
    Inertial {
        mass: 1.5,
        com: [0.0, 0.15, 0.0],
        rpy: [0.0; 3],
        tensor: sym(0.012, 0.0, 0.0, 0.0015, 0.0, 0.012),
    }
}
fn r_forearm() -> Inertial {
    Inertial {
        mass: 0.8,
        com: [0.0, 0.0, -0.1],
        rpy: [0.0, 0.2, 0.0],
        tensor: sym(0.003, 0.0001, 0.0, 0.003, 0.0, 0.0005),
    }
}
fn r_gripper() -> Inertial {
    Inertial {
        mass: 0.3,
        com: [0.0, 0.01, -0.04],
        rpy: [0.3, 0.0, -0.2],
        tensor: sym(0.0004, 0.0, 0.0, 0.0003, 1e-5, 0.0002),
    }
}

/// Placement of the fixed `head_joint` and `r_gripper_joint` in their parent link frames.
fn head_origin() -> ([f64; 3], [f64; 3]) {
    ([0.0, 0.0, 0.55], [0.0, 0.0, 0.3])
}
fn gripper_origin() -> ([f64; 3], [f64; 3]) {
    ([0.0, 0.0, -0.22], [0.0, 0.0, FRAC_PI_4])
}

/// The inertia of `parent` plus `child` (placed at `origin` in the parent frame), about the
/// parent origin, by the textbook sums: m = Σ m_k, h = Σ m_k c_k, I_o = Σ R_k I_k R_kᵀ +
/// m_k [c_k]×[c_k]×ᵀ, with c_k and R_k of every link in the parent frame.
fn hand_merged(
    parent: &Inertial,
    child: &Inertial,
    origin: ([f64; 3], [f64; 3]),
) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let r_child = rpy(origin.1[0], origin.1[1], origin.1[2]);
    let p_child = Vector3::from(origin.0);
    let parts = [
        (
            parent.mass,
            Vector3::from(parent.com),
            rpy(parent.rpy[0], parent.rpy[1], parent.rpy[2]),
            parent.tensor,
        ),
        (
            child.mass,
            p_child + r_child * Vector3::from(child.com),
            r_child * rpy(child.rpy[0], child.rpy[1], child.rpy[2]),
            child.tensor,
        ),
    ];
    let mut m = 0.0;
    let mut h = Vector3::zeros();
    let mut i_o = Matrix3::zeros();
    for (mass, c, r, tensor) in parts {
        m += mass;
        h += c * mass;
        i_o += r * tensor * r.transpose() + parallel_axis(&c) * mass;
    }
    (m, h, i_o)
}

#[test]
fn branching_total_mass_drops_only_what_is_rigid_with_the_root() {
    let text = read_model_text("branching_test.urdf");
    // Sum of every <mass value="..."/> of the file, read from the text.
    let sum_of_link_masses: f64 = text
        .split("<mass value=\"")
        .skip(1)
        .map(|s| s[..s.find('"').unwrap()].parse::<f64>().unwrap())
        .sum();
    assert!(
        (sum_of_link_masses - 15.8).abs() < 1e-12,
        "{sum_of_link_masses}"
    );
    let model = Model::from_urdf_str(&text).unwrap();
    // `world` (the root) has no inertial and nothing else is rigid with it.
    assert!((model.total_mass() - sum_of_link_masses).abs() < 1e-12);

    // Now give the root 50 kg and bolt a 7 kg pedestal to it: both are part of the fixed base.
    let heavy_root = text.replace(
        "<link name=\"world\"/>",
        "<link name=\"world\"><inertial><mass value=\"50\"/>\
         <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\
         <joint name=\"pedestal_joint\" type=\"fixed\"><parent link=\"world\"/>\
         <child link=\"pedestal\"/><origin xyz=\"0 0 0.1\"/></joint>\
         <link name=\"pedestal\"><inertial><origin xyz=\"0 0 0.05\"/><mass value=\"7\"/>\
         <inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial></link>",
    );
    let heavy = Model::from_urdf_str(&heavy_root).unwrap();
    // The 57 kg added to the fixed base do not count: the moving mass is unchanged.
    assert!((heavy.total_mass() - sum_of_link_masses).abs() < 1e-12);
    let pedestal = heavy.frame(heavy.frame_id("pedestal").unwrap()).unwrap();
    assert_eq!(pedestal.body, None);
    assert_eq!(pedestal.placement.translation, Vector3::new(0.0, 0.0, 0.1));
    assert_eq!(heavy.dof(), model.dof());
}

#[test]
fn branching_merged_inertias_equal_the_hand_computed_sums() {
    let model = load_model_file("branching_test.urdf");
    // q order: torso_joint, l_shoulder_joint, l_elbow_joint, r_shoulder_joint, r_elbow_joint.
    for (body, parent, child, origin) in [
        (0, torso(), head(), head_origin()),
        (4, r_forearm(), r_gripper(), gripper_origin()),
    ] {
        let (m, h, i_o) = hand_merged(&parent, &child, origin);
        let got = model.inertia(body);
        let err_h = (got.first_moment - h).amax();
        let err_i = (got.inertia_origin - i_o).amax();
        println!(
            "merged body {body}: |Δm| {:.3e}, |Δh| {err_h:.3e}, |ΔI_o| {err_i:.3e}",
            (got.mass - m).abs()
        );
        assert!((got.mass - m).abs() < 1e-14);
        assert!(err_h < 1e-14 && err_i < 1e-14, "{err_h} {err_i}");
    }
    // The massless link: body 1 (l_shoulder_joint moves l_upper_arm) has nothing.
    assert_eq!(*model.inertia(1), SpatialInertia::zero());
    // Bodies without fixed children keep their own inertia.
    assert_eq!(*model.inertia(2), l_forearm().spatial());
    assert_eq!(*model.inertia(3), r_upper_arm().spatial());
}

#[test]
fn branching_joint_data_limits_friction_and_plain_transmission() {
    let model = load_model_file("branching_test.urdf");
    let j = model.joints();
    assert_eq!(model.parents(), &[None, Some(0), Some(1), Some(0), Some(3)]);
    // Continuous: revolute without position limits, effort/velocity kept.
    assert_eq!(j[0].kind, JointKind::Revolute);
    assert_eq!(
        (j[0].limits.lower, j[0].limits.upper),
        (f64::NEG_INFINITY, f64::INFINITY)
    );
    assert_eq!((j[0].limits.effort, j[0].limits.velocity), (200.0, 2.0));
    assert_eq!((j[0].damping, j[0].friction), (0.5, 0.1));
    assert_eq!((j[2].damping, j[2].friction), (0.2, 0.05));
    assert_eq!((j[1].limits.lower, j[1].limits.upper), (-2.0, 2.0));
    // Odd axis (0, 0.6, 0.8) and the prismatic axis (0, 0, −1).
    assert!((j[1].axis.vector() - Vector3::new(0.0, 0.6, 0.8)).amax() < 1e-15);
    assert_eq!(j[4].kind, JointKind::Prismatic);
    assert_eq!(j[4].axis.vector(), Vector3::new(0.0, 0.0, -1.0));
    assert_eq!((j[4].limits.lower, j[4].limits.upper), (0.0, 0.2));
    // The ROS transmission of l_elbow_joint has no drake tags: no rotor inertia anywhere.
    assert!(model.armature().all(|a| a == 0.0));
}

/// branching_test.urdf built by hand with ModelBuilder, `head` and `r_gripper` kept as separate
/// bodies on revolute joints that the test holds at 0. Bodies: 0 torso, 1 head (locked),
/// 2 l_upper_arm, 3 l_forearm, 4 r_upper_arm, 5 r_forearm, 6 r_gripper (locked).
fn branching_by_hand() -> Model {
    let mut b = ModelBuilder::new("branching_by_hand");
    let z = Vector3::z();
    let torso_b = b
        .add_joint(
            "torso_joint",
            JointKind::Revolute,
            None,
            pose([0.0, 0.0, 0.5], [0.0; 3]),
            z,
            torso().spatial(),
        )
        .unwrap();
    let (hx, hr) = head_origin();
    let head_b = b
        .add_joint(
            "head_lock",
            JointKind::Revolute,
            Some(torso_b),
            pose(hx, hr),
            z,
            head().spatial(),
        )
        .unwrap();
    let lua = b
        .add_joint(
            "l_shoulder_joint",
            JointKind::Revolute,
            Some(torso_b),
            pose([0.05, 0.22, 0.4], [0.2, -0.1, 0.3]),
            Vector3::new(0.0, 0.6, 0.8),
            SpatialInertia::zero(),
        )
        .unwrap();
    let lfa = b
        .add_joint(
            "l_elbow_joint",
            JointKind::Revolute,
            Some(lua),
            pose([0.0, 0.0, -0.3], [0.0; 3]),
            Vector3::y(),
            l_forearm().spatial(),
        )
        .unwrap();
    let rua = b
        .add_joint(
            "r_shoulder_joint",
            JointKind::Revolute,
            Some(torso_b),
            pose([0.05, -0.22, 0.4], [FRAC_PI_2, 0.0, 0.0]),
            Vector3::x(),
            r_upper_arm().spatial(),
        )
        .unwrap();
    let rfa = b
        .add_joint(
            "r_elbow_joint",
            JointKind::Prismatic,
            Some(rua),
            pose([0.0, 0.3, 0.0], [-FRAC_PI_2, 0.0, 0.0]),
            -z,
            r_forearm().spatial(),
        )
        .unwrap();
    let (gx, gr) = gripper_origin();
    let grip = b
        .add_joint(
            "gripper_lock",
            JointKind::Revolute,
            Some(rfa),
            pose(gx, gr),
            z,
            r_gripper().spatial(),
        )
        .unwrap();
    b.add_frame("world", None, Transform::identity()).unwrap();
    for (name, body) in [
        ("torso", torso_b),
        ("head", head_b),
        ("l_upper_arm", lua),
        ("l_forearm", lfa),
        ("r_upper_arm", rua),
        ("r_forearm", rfa),
        ("r_gripper", grip),
    ] {
        b.add_frame(name, Some(body), Transform::identity())
            .unwrap();
    }
    b.add_frame("l_tool", Some(lfa), pose([0.0, 0.0, -0.25], [PI, 0.0, 0.0]))
        .unwrap();
    b.build().unwrap()
}

#[test]
fn branching_crba_gravity_and_frames_equal_the_unmerged_tree() {
    let urdf = load_model_file("branching_test.urdf");
    let hand = branching_by_hand();
    let (mut du, mut dh) = (urdf.create_data(), hand.create_data());
    // URDF dof k is hand body `map[k]`; hand bodies 1 and 6 are the locked joints.
    let map = [0usize, 2, 3, 4, 5];
    let mut rng = XorShift64Star(0x5eed_1234_abcd_0001);
    let (mut err_a, mut err_g, mut err_f): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for _ in 0..40 {
        let q = rng.vector(5, 2.0);
        let mut q_full = vec![0.0; 7];
        for (k, &i) in map.iter().enumerate() {
            q_full[i] = q[k];
        }
        let au: DMatrix<f64> = mass_matrix(&urdf, &mut du, &q).unwrap().clone();
        let ah = mass_matrix(&hand, &mut dh, &q_full).unwrap();
        for r in 0..5 {
            for c in 0..5 {
                err_a = err_a.max((au[(r, c)] - ah[(map[r], map[c])]).abs());
            }
        }
        let gu = gravity_torques(&urdf, &mut du, &q).unwrap().clone();
        let gh = gravity_torques(&hand, &mut dh, &q_full).unwrap();
        for k in 0..5 {
            err_g = err_g.max((gu[k] - gh[map[k]]).abs());
        }
        forward_kinematics(&urdf, &mut du, &q).unwrap();
        forward_kinematics(&hand, &mut dh, &q_full).unwrap();
        for name in urdf.frame_names() {
            let pu = du.frame_poses[urdf.frame_id(name).unwrap().0].to_homogeneous();
            let ph = dh.frame_poses[hand.frame_id(name).unwrap().0].to_homogeneous();
            err_f = err_f.max((pu - ph).amax());
        }
    }
    println!("branching: max |ΔA| {err_a:.3e}, |Δg| {err_g:.3e}, |Δframe| {err_f:.3e}");
    assert!(
        err_a < 1e-12 && err_g < 1e-12 && err_f < 1e-14,
        "{err_a} {err_g} {err_f}"
    );
}

// ---------------------------------------------------------------------------------------------
// Rules on inline URDF
// ---------------------------------------------------------------------------------------------

fn robot(body: &str) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"t\" xmlns:drake=\"http://drake.mit.edu\">\n{body}\n</robot>"
    )
}

fn link(name: &str) -> String {
    format!(
        "<link name=\"{name}\"><inertial><origin xyz=\"0.1 0 0\"/><mass value=\"1\"/>\
         <inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.02\" iyz=\"0\" izz=\"0.02\"/></inertial></link>"
    )
}

fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        "<joint name=\"{name}\" type=\"{kind}\"><parent link=\"{parent}\"/><child link=\"{child}\"/>\
         <origin xyz=\"0.3 0 0\"/><axis xyz=\"0 0 1\"/>{extra}</joint>"
    )
}

#[test]
fn joint_order_is_depth_first_in_file_order() {
    // Tree: root → ja → A → jc → C, and root → jb → B, listed in the file as jc, jb, ja.
    // At `root`, jb comes before ja in the file, so q = (jb, ja, jc).
    let xml = robot(
        &[
            "<link name=\"root\"/>".to_string(),
            link("A"),
            link("B"),
            link("C"),
            joint("jc", "revolute", "A", "C", ""),
            joint("jb", "revolute", "root", "B", ""),
            joint("ja", "revolute", "root", "A", ""),
        ]
        .concat(),
    );
    let model = Model::from_urdf_str(&xml).unwrap();
    assert_eq!(model.joint_names().collect::<Vec<_>>(), ["jb", "ja", "jc"]);
    assert_eq!(model.parents(), &[None, None, Some(1)]);
    // A serial chain listed backwards is numbered from the root.
    let chain = robot(
        &[
            link("l3"),
            joint("j3", "revolute", "l2", "l3", ""),
            link("l2"),
            joint("j2", "prismatic", "l1", "l2", ""),
            "<link name=\"l0\"/>".to_string(),
            link("l1"),
            joint("j1", "continuous", "l0", "l1", ""),
        ]
        .concat(),
    );
    let model = Model::from_urdf_str(&chain).unwrap();
    assert_eq!(model.joint_names().collect::<Vec<_>>(), ["j1", "j2", "j3"]);
    assert_eq!(model.parents(), &[None, Some(0), Some(1)]);
}

#[test]
fn limit_rules() {
    let xml = robot(
        &[
            "<link name=\"base\"/>".to_string(),
            link("a"),
            link("b"),
            link("c"),
            link("d"),
            link("e"),
            // no <limit> at all: urdf-rs reads zeros → no limits
            joint("no_limit", "revolute", "base", "a", ""),
            // explicit all-zero <limit>: the same
            joint(
                "zero_limit",
                "revolute",
                "a",
                "b",
                "<limit lower=\"0\" upper=\"0\" effort=\"0\" velocity=\"0\"/>",
            ),
            // lower = upper = 0 with an effort limit: the file really locks the range to [0, 0]
            joint(
                "locked",
                "prismatic",
                "b",
                "c",
                "<limit effort=\"5\" velocity=\"1\"/>",
            ),
            // continuous ignores lower/upper, keeps effort/velocity
            joint(
                "cont",
                "continuous",
                "c",
                "d",
                "<limit lower=\"-1\" upper=\"1\" effort=\"7\" velocity=\"0\"/>",
            ),
            joint(
                "normal",
                "revolute",
                "d",
                "e",
                "<limit lower=\"-1.5\" upper=\"0.5\" effort=\"0\" velocity=\"3\"/>",
            ),
        ]
        .concat(),
    );
    let model = Model::from_urdf_str(&xml).unwrap();
    let inf = f64::INFINITY;
    let lim: Vec<_> = model
        .joints()
        .iter()
        .map(|j| {
            (
                j.limits.lower,
                j.limits.upper,
                j.limits.effort,
                j.limits.velocity,
            )
        })
        .collect();
    assert_eq!(lim[0], (-inf, inf, inf, inf));
    assert_eq!(lim[1], (-inf, inf, inf, inf));
    assert_eq!(lim[2], (0.0, 0.0, 5.0, 1.0));
    assert_eq!(lim[3], (-inf, inf, 7.0, inf));
    assert_eq!(lim[4], (-1.5, 0.5, inf, 3.0));
    assert!(
        Model::from_urdf_str(&xml).unwrap().gravity_acceleration() == Vector3::new(0.0, 0.0, -9.81)
    );
}

#[test]
fn inertial_origin_rotates_the_tensor() {
    // Ixx = 0.1, Iyy = 0.2, Izz = 0.3 in axes turned by yaw = π/2: in the link frame the
    // x and y moments swap.
    let xml = robot(
        "<link name=\"base\"/><link name=\"a\"><inertial><origin xyz=\"0 0 0\" rpy=\"0 0 1.5707963267948966\"/>\
         <mass value=\"2\"/><inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.2\" iyz=\"0\" izz=\"0.3\"/></inertial></link>\
         <joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"a\"/></joint>",
    );
    let model = Model::from_urdf_str(&xml).unwrap();
    let i = model.inertia(0).inertia_com();
    assert!(
        (i - Matrix3::from_diagonal(&Vector3::new(0.2, 0.1, 0.3))).amax() < 1e-15,
        "{i}"
    );
    // The URDF default axis is x.
    assert_eq!(model.joints()[0].axis.vector(), Vector3::x());
}

#[test]
fn moving_joints_below_fixed_links_compose_the_fixed_origins() {
    // base —fixed→ pedestal —j1→ l1 —fixed→ bracket —j2→ l2: the placement of j1 is the
    // pedestal origin, that of j2 the bracket origin times its own.
    let xml = robot(
        &[
            "<link name=\"base\"/>".to_string(),
            link("pedestal"),
            link("l1"),
            link("bracket"),
            link("l2"),
            "<joint name=\"fp\" type=\"fixed\"><parent link=\"base\"/><child link=\"pedestal\"/>\
         <origin xyz=\"0.1 0.2 0.3\" rpy=\"0.3 -0.2 0.1\"/></joint>"
                .to_string(),
            "<joint name=\"j1\" type=\"revolute\"><parent link=\"pedestal\"/><child link=\"l1\"/>\
         <origin xyz=\"0 0 0.4\" rpy=\"0 0.5 0\"/><axis xyz=\"0 1 0\"/></joint>"
                .to_string(),
            "<joint name=\"fb\" type=\"fixed\"><parent link=\"l1\"/><child link=\"bracket\"/>\
         <origin xyz=\"0.25 0 0.05\" rpy=\"1.0 0 -0.4\"/></joint>"
                .to_string(),
            "<joint name=\"j2\" type=\"prismatic\"><parent link=\"bracket\"/><child link=\"l2\"/>\
         <origin xyz=\"0 0.1 0\" rpy=\"0 0 0.7\"/><axis xyz=\"1 1 0\"/></joint>"
                .to_string(),
        ]
        .concat(),
    );
    let model = Model::from_urdf_str(&xml).unwrap();
    assert_eq!(model.dof(), 2);
    let mut data = model.create_data();
    let q = [0.8, 0.3];
    forward_kinematics(&model, &mut data, &q).unwrap();
    let h = |t: Transform| t.to_homogeneous();
    let fp = h(pose([0.1, 0.2, 0.3], [0.3, -0.2, 0.1]));
    let j1 = h(pose([0.0, 0.0, 0.4], [0.0, 0.5, 0.0]))
        * nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), q[0]).to_homogeneous();
    let fb = h(pose([0.25, 0.0, 0.05], [1.0, 0.0, -0.4]));
    let axis = Vector3::new(1.0, 1.0, 0.0).normalize();
    let j2 = h(pose([0.0, 0.1, 0.0], [0.0, 0.0, 0.7]))
        * nalgebra::Translation3::from(axis * q[1]).to_homogeneous();
    let expected = [
        ("pedestal", fp),
        ("l1", fp * j1),
        ("bracket", fp * j1 * fb),
        ("l2", fp * j1 * fb * j2),
    ];
    for (name, t) in expected {
        let got = data.frame_poses[model.frame_id(name).unwrap().0].to_homogeneous();
        assert!((got - t).amax() < 1e-14, "{name}: {got} vs {t}");
    }
    // The pedestal is part of the base; the bracket's 1 kg is merged into body 0 (l1).
    assert!((model.total_mass() - 3.0).abs() < 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Rotor inertia from <transmission>
// ---------------------------------------------------------------------------------------------

fn transmission(name: &str, joint: &str, tags: &str) -> String {
    format!(
        "<transmission name=\"{name}\"><type>transmission_interface/SimpleTransmission</type>\
         <joint name=\"{joint}\"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>\
         <actuator name=\"{name}_motor\"><mechanicalReduction>12</mechanicalReduction>{tags}</actuator>\
         </transmission>"
    )
}

fn two_link(extra: &str) -> String {
    robot(
        &[
            "<link name=\"base\"/>".to_string(),
            link("l1"),
            link("l2"),
            joint("j1", "revolute", "base", "l1", ""),
            joint("j2", "revolute", "l1", "l2", ""),
            extra.to_string(),
        ]
        .concat(),
    )
}

#[test]
fn transmission_rotor_inertia_adds_g2_j_to_the_diagonal() {
    let q = [0.4, -1.1];
    let without = Model::from_urdf_str(&two_link("")).unwrap();
    let with = Model::from_urdf_str(&two_link(&transmission(
        "t2",
        "j2",
        "<drake:rotor_inertia value=\"0.003\"/><drake:gear_ratio value=\"-12\"/>",
    )))
    .unwrap();
    let diff = mass_matrix_of(&with, &q) - mass_matrix_of(&without, &q);
    println!("ΔA with G = −12, J = 0.003:\n{diff}");
    assert!((diff[(1, 1)] - 144.0 * 0.003).abs() < 1e-13, "{diff}");
    assert!(diff[(0, 0)].abs() < 1e-15 && diff[(0, 1)].abs() < 1e-15);
    // Without drake:gear_ratio the ratio is 1 (Drake's default).
    let unit = Model::from_urdf_str(&two_link(&transmission(
        "t1",
        "j1",
        "<drake:rotor_inertia value=\"0.5\"/>",
    )))
    .unwrap();
    let diff = mass_matrix_of(&unit, &q) - mass_matrix_of(&without, &q);
    assert!(
        (diff[(0, 0)] - 0.5).abs() < 1e-13 && diff[(1, 1)].abs() < 1e-15,
        "{diff}"
    );
    // A transmission without the tags changes nothing.
    let plain = Model::from_urdf_str(&two_link(&transmission("t1", "j1", ""))).unwrap();
    assert_eq!(plain, without);
}

/// Removes every `<transmission name=…>…</transmission>` element (not the word in comments).
fn strip_transmissions(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(start) = rest.find("<transmission ") {
        out.push_str(&rest[..start]);
        let end = rest[start..].find("</transmission>").unwrap() + start + "</transmission>".len();
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

#[test]
fn puma_corke_transmissions_give_the_published_reflected_rotor_inertia() {
    let text = read_model_text("puma560_corke.urdf");
    let stripped = strip_transmissions(&text);
    assert_eq!(text.matches("<drake:rotor_inertia").count(), 6);
    assert!(!stripped.contains("<drake:rotor_inertia"));
    let with = Model::from_urdf_str(&text).unwrap();
    let without = Model::from_urdf_str(&stripped).unwrap();
    // puma560.json rtb_standard_dh links[i].G2Jm_reflected (G² Jm from Corke's Jm and G).
    let reflected = [0.78403, 2.324815, 0.576873, 0.190791, 0.170706, 0.194065];
    let q = [0.3, -0.4, 1.2, 0.5, -0.8, 2.0];
    let diff = mass_matrix_of(&with, &q) - mass_matrix_of(&without, &q);
    let mut worst: f64 = 0.0;
    for i in 0..6 {
        worst = worst.max((diff[(i, i)] - reflected[i]).abs());
        for j in 0..6 {
            if i != j {
                assert!(diff[(i, j)].abs() < 1e-14);
            }
        }
    }
    println!("PUMA Corke: max |ΔA_ii − G²Jm| = {worst:.3e}");
    // The json rounds G²Jm to 6 decimals.
    assert!(worst < 1e-6, "{worst}");

    // Published M(qn) of RTB-python test_inertia (incl. G²Jm), 4 decimals.
    let err = (mass_matrix_of(&with, &puma560::QN) - puma560::rtb_inertia_at_qn()).amax();
    println!("PUMA Corke URDF: max |M(qn) − RTB| = {err:.3e}");
    assert!(err <= 5.1e-5, "{err}");
}

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

/// Loads `xml`, expects `OscError::Urdf` from `<string>` whose message names every `names`.
fn expect_error(xml: &str, names: &[&str]) -> String {
    expect_error_with(xml, &UrdfOptions::default(), names)
}

/// As [`expect_error`] with loader options `options`.
fn expect_error_with(xml: &str, options: &UrdfOptions, names: &[&str]) -> String {
    match Model::from_urdf_str_with(xml, options) {
        Err(OscError::Urdf {
            source_name,
            message,
        }) => {
            assert_eq!(source_name, "<string>");
            for name in names {
                assert!(
                    message.contains(name),
                    "message `{message}` does not name {name}"
                );
            }
            println!("{message}");
            message
        }
        other => panic!("expected a URDF error naming {names:?}, got {other:?}"),
    }
}

#[test]
fn error_two_roots() {
    let xml = robot(
        &[
            link("a"),
            link("b"),
            link("c"),
            joint("j1", "revolute", "a", "b", ""),
        ]
        .concat(),
    );
    expect_error(&xml, &["root", "`a`", "`c`"]);
}

#[test]
fn error_cycle() {
    // Every link is a child: no root at all.
    let xml = robot(
        &[
            link("a"),
            link("b"),
            link("c"),
            joint("j1", "revolute", "a", "b", ""),
            joint("j2", "revolute", "b", "c", ""),
            joint("j3", "revolute", "c", "a", ""),
        ]
        .concat(),
    );
    expect_error(&xml, &["cycle", "`j1`", "`j2`", "`j3`"]);
    // One proper root, and a cycle hanging off nothing.
    let xml = robot(
        &[
            "<link name=\"base\"/>".to_string(),
            link("a"),
            link("b"),
            link("c"),
            joint("j0", "revolute", "base", "c", ""),
            joint("ja", "revolute", "a", "b", ""),
            joint("jb", "revolute", "b", "a", ""),
        ]
        .concat(),
    );
    let message = expect_error(&xml, &["cycle", "`ja`", "`jb`"]);
    assert!(!message.contains("`j0`"), "{message}");
}

#[test]
fn error_missing_parent_link() {
    let xml = robot(
        &[
            link("a"),
            link("b"),
            joint("j1", "revolute", "ghost", "b", ""),
            joint("j0", "revolute", "a", "b", ""),
        ]
        .concat(),
    );
    expect_error(&xml, &["`j1`", "`ghost`"]);
    let xml = robot(&[link("a"), joint("j1", "revolute", "a", "phantom", "")].concat());
    expect_error(&xml, &["`j1`", "`phantom`"]);
}

#[test]
fn error_link_with_two_parents() {
    let xml = robot(
        &[
            link("a"),
            link("b"),
            link("c"),
            joint("j1", "revolute", "a", "b", ""),
            joint("j2", "revolute", "a", "c", ""),
            joint("j3", "revolute", "b", "c", ""),
        ]
        .concat(),
    );
    expect_error(&xml, &["`c`", "`j2`", "`j3`", "two parent"]);
}

#[test]
fn mimic_joints_load_as_independent_joints_with_a_warning() {
    let plain = Model::from_urdf_str(&two_link("")).unwrap();
    assert!(plain.warnings().is_empty(), "{:?}", plain.warnings());
    let xml = two_link("").replace(
        "<child link=\"l2\"/>",
        "<child link=\"l2\"/><mimic joint=\"j1\" multiplier=\"2\" offset=\"0.1\"/>",
    );
    let mimic = Model::from_urdf_str(&xml).unwrap();
    // The same model (two independent coordinates) ...
    assert_eq!(mimic.dof(), 2);
    let q = [0.4, -1.1];
    assert_eq!(mass_matrix_of(&mimic, &q), mass_matrix_of(&plain, &q));
    // ... with the coupling reported, in strict mode as well.
    let strict = Model::from_urdf_str_with(&xml, &UrdfOptions::strict()).unwrap();
    for m in [&mimic, &strict] {
        assert_eq!(m.warnings().len(), 1);
        let w = &m.warnings()[0];
        assert!(
            w.contains("`j2` mimics joint `j1`")
                && w.contains("multiplier 2")
                && w.contains("offset 0.1"),
            "{w}"
        );
    }
}

#[test]
fn visual_collision_gazebo_and_material_elements_are_never_parsed() {
    // Geometry that urdf-rs alone rejects ("missing field `filename`"), as in iCub and Romeo,
    // and a top-level material with a texture without a file name.
    let junk = "<visual><geometry><mesh/></geometry><material name=\"m\"><texture/></material></visual>\
                <collision><geometry><mesh/></geometry></collision>";
    let xml = two_link("<gazebo reference=\"l1\"><material>Gazebo/Grey</material><mesh/></gazebo>")
        .replacen(
            "<link name=\"l1\">",
            &format!("<link name=\"l1\">{junk}"),
            1,
        )
        .replacen(
            "xmlns:drake=\"http://drake.mit.edu\">",
            "xmlns:drake=\"http://drake.mit.edu\"><material name=\"grey\"><texture/></material>",
            1,
        );
    assert!(
        xml.contains("<texture/>") && xml.contains("<mesh/>"),
        "{xml}"
    );
    let model = Model::from_urdf_str(&xml).unwrap();
    let plain = Model::from_urdf_str(&two_link("")).unwrap();
    let q = [0.3, 0.7];
    assert_eq!(mass_matrix_of(&model, &q), mass_matrix_of(&plain, &q));
    assert!(model.warnings().is_empty());
}

#[test]
fn error_xml_nested_too_deep_instead_of_a_stack_overflow() {
    // 15 000 levels: urdf-rs's recursive descent would overflow the stack.
    let deep = format!(
        "<robot name=\"d\"><link name=\"a\"/>{}{}</robot>",
        "<x>".repeat(15_000),
        "</x>".repeat(15_000)
    );
    expect_error(&deep, &["levels deep"]);
    let in_link = format!(
        "<robot name=\"d\"><link name=\"a\">{}{}</link></robot>",
        "<x>".repeat(15_000),
        "</x>".repeat(15_000)
    );
    expect_error(&in_link, &["levels deep"]);
}

#[test]
fn error_what_used_to_be_accepted_silently() {
    let base = two_link("");
    // An empty or blank link name (also in strict mode).
    let blank = base
        .replace("name=\"l1\"", "name=\" \"")
        .replace("link=\"l1\"", "link=\" \"");
    assert!(blank.contains("name=\" \""), "{blank}");
    expect_error(&blank, &["empty name"]);
    expect_error_with(&blank, &UrdfOptions::strict(), &["empty name"]);
    // Text before the XML declaration, or after the robot.
    expect_error(&format!("hello {base}"), &["text outside"]);
    expect_error(&format!("{base} trailing"), &["text outside"]);
    // A second <robot> element.
    expect_error(
        &format!("{base}<robot name=\"x\"><link name=\"a\"/></robot>"),
        &["second top-level"],
    );
    // mass = 1e308 (A would overflow to 6e306 and a joint would "move no inertia").
    let heavy = base.replacen("<mass value=\"1\"/>", "<mass value=\"1e308\"/>", 1);
    expect_error(&heavy, &["`l1`", "1e308", "plausible"]);
    // Whitespace, comments and the declaration around the robot stay fine.
    Model::from_urdf_str(&format!("\n  <!-- a comment -->\n{base}\n<!-- end -->\n")).unwrap();
}

#[test]
fn rounding_level_inertia_violations_are_repaired_and_reported() {
    // TIAGo's `base_antenna_left_link` (mass 1e-6 kg): principal moments
    // (9.087e-8, −3.535e-8, 3.501e-8), a violation far below 1e-6 kg·m².
    let tiago = "ixx=\"0.00000002371\" ixy=\"0.00000006119\" ixz=\"0.00000001179\" \
                 iyy=\"0.00000002833\" iyz=\"0.00000000774\" izz=\"0.00000003849\"";
    let xml = two_link("").replacen(
        "ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.02\" iyz=\"0\" izz=\"0.02\"",
        tiago,
        1,
    );
    assert!(xml.contains("0.00000006119"), "{xml}");
    let model = Model::from_urdf_str(&xml).unwrap();
    assert_eq!(model.warnings().len(), 1);
    let w = &model.warnings()[0];
    assert!(
        w.contains("`l1`") && w.contains("-3.53") && w.contains("repaired"),
        "{w}"
    );
    // The repaired tensor is the PSD projection: principal moments (9.087e-8, 0, 3.501e-8).
    let about_com = model.inertia(0).inertia_com();
    let eig = about_com.symmetric_eigenvalues();
    let mut e = [eig[0], eig[1], eig[2]];
    e.sort_by(f64::total_cmp);
    assert!(e[0].abs() < 1e-16, "{e:?}"); // 0, up to I_o − m c c recovering I_c
    assert!(
        (e[1] - 3.500846e-8).abs() < 1e-13 && (e[2] - 9.087010e-8).abs() < 1e-13,
        "{e:?}"
    );
    // Strict mode rejects it, naming the option.
    let message = expect_error_with(
        &xml,
        &UrdfOptions::strict(),
        &["`l1`", "reject_rounded_inertias"],
    );
    assert!(message.contains("rounding"), "{message}");
    // A real violation (−0.01 kg·m², far above both tolerances) is still an error.
    let negative = two_link("").replacen("ixx=\"0.01\"", "ixx=\"-0.01\"", 1);
    expect_error(&negative, &["`l1`", "not physical"]);
}

#[test]
fn error_floating_planar_spherical_joints() {
    for kind in ["floating", "planar", "spherical"] {
        let xml = robot(
            &[
                "<link name=\"base\"/>".to_string(),
                link("a"),
                joint("odd", kind, "base", "a", ""),
            ]
            .concat(),
        );
        expect_error(&xml, &["`odd`", kind]);
    }
}

#[test]
fn error_zero_axis() {
    let xml = two_link("").replacen("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 0 0\"/>", 2);
    // Both joints have a zero axis now; the first in q order is reported.
    expect_error(&xml, &["`j1`", "axis"]);
}

#[test]
fn error_negative_mass() {
    let xml = two_link("").replacen("<mass value=\"1\"/>", "<mass value=\"-1\"/>", 2);
    let xml = xml.replacen("<mass value=\"-1\"/>", "<mass value=\"1\"/>", 1); // only l2
    expect_error(&xml, &["`l2`", "mass"]);
}

#[test]
fn error_non_physical_inertia() {
    // Principal moments (0.01, 0.01, 0.05) violate Ixx + Iyy ≥ Izz.
    let triangle = two_link("").replacen(
        "iyy=\"0.02\" iyz=\"0\" izz=\"0.02\"",
        "iyy=\"0.01\" iyz=\"0\" izz=\"0.05\"",
        1,
    );
    let message = expect_error_with(&triangle, &UrdfOptions::strict(), &["`l1`", "not physical"]);
    assert!(message.contains("triangle"), "{message}");
    // ... which the default options accept (the published PUMA data need it),
    Model::from_urdf_str(&triangle).unwrap();
    // but a negative principal moment is rejected by both.
    let negative = two_link("")
        .replacen("ixx=\"0.01\"", "ixx=\"-0.01\"", 2)
        .replacen("ixx=\"-0.01\"", "ixx=\"0.01\"", 1);
    expect_error(&negative, &["`l2`", "not physical"]);
    expect_error_with(&negative, &UrdfOptions::strict(), &["`l2`", "not physical"]);
}

#[test]
fn error_transmission_naming_an_unknown_joint() {
    let xml = two_link(&transmission(
        "t9",
        "j9",
        "<drake:rotor_inertia value=\"0.1\"/>",
    ));
    expect_error(&xml, &["`t9`", "`j9`"]);
    // Without drake tags osc reads nothing from it: it is ignored with a warning, as ROS's
    // urdfdom ignores transmissions (TALOS's one-arm file keeps the transmissions of the
    // whole robot).
    let xml = two_link(&transmission("t8", "j8", ""));
    let model = Model::from_urdf_str(&xml).unwrap();
    assert_eq!(model.warnings().len(), 1);
    assert!(model.warnings()[0].contains("`t8`") && model.warnings()[0].contains("`j8`"));
    // A rotor on a fixed joint cannot be honoured.
    let xml = robot(
        &[
            "<link name=\"base\"/>".to_string(),
            link("a"),
            joint("weld", "fixed", "base", "a", ""),
            transmission("tw", "weld", "<drake:rotor_inertia value=\"0.1\"/>"),
        ]
        .concat(),
    );
    expect_error(&xml, &["`tw`", "`weld`"]);
}

#[test]
fn error_malformed_xml() {
    let xml = "<robot name=\"t\"><link name=\"a\"><inertial></link></robot>";
    expect_error(xml, &["XML"]);
    let xml = robot(&[link("a"), link("b"), joint("j", "revolute", "a", "b", "")].concat())
        .replace("</robot>", "");
    expect_error(&xml, &["XML"]);
}

#[test]
fn error_missing_file_names_the_path() {
    let path = models_dir().join("no_such_robot.urdf");
    match Model::from_urdf_file(&path) {
        Err(e @ OscError::Urdf { .. }) => {
            let OscError::Urdf {
                source_name,
                message,
            } = &e
            else {
                unreachable!()
            };
            assert_eq!(source_name, &path.display().to_string());
            assert!(e.to_string().contains("no_such_robot.urdf"), "{e}");
            assert!(message.contains("read"), "{message}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn error_messages_name_the_joint_once() {
    let xml = two_link("").replacen(
        "<axis xyz=\"0 0 1\"/>",
        "<axis xyz=\"0 0 1\"/><limit lower=\"5\" upper=\"1\" effort=\"1\" velocity=\"1\"/>",
        1,
    );
    let message = expect_error(&xml, &["`j1`", "lower limit 5"]);
    assert_eq!(message.matches("joint `j1`").count(), 1, "{message}");
}

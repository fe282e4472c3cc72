//! Chapter 6, inertial properties (`osc_core::inertial`): effective mass and inertia
//! (eq. 6.3–6.5) against the acceleration response of the articulated-body algorithm, the
//! blocks of Λ0⁻¹ (eq. 6.1, 6.2, 6.7) against dense references, the extremes against the sphere
//! map, the ellipsoid and belted ellipsoid (eq. 6.8) by their construction, Corke's published
//! Λ0(qn) of the PUMA 560, the bound m_u(Λ_v) ≤ uᵀ[Λ0]_vv u, typed errors and no allocation.

mod support;

use nalgebra::{DMatrix, Matrix3, Matrix6, Vector3, Vector6};
use osc_core::dynamics::{forward_dynamics, ltdl_factor, mass_matrix, update_joint_space_model};
use osc_core::inertial::{
    DirectionGrid, EllipsoidKind, InertialBlock, InertialProperties, effective_mass_from_inverse,
    principal_axes_from_inverse, sphere_map,
};
use osc_core::kinematics::point_jacobian;
use osc_core::{FrameId, Model, OscError};
use support::counting_allocator::{CountingAllocator, allocations_after_warm_up};
use support::model_files::load_model_file;
use support::puma560::QN;
use support::rng::{UniformSource, XorShift64Star};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// The arms of the tests, with the frame at which they are analysed and a tool point on it.
const ARMS: [(&str, &str, [f64; 3]); 3] = [
    ("puma560_corke.urdf", "flange", [0.0, 0.0, 0.1]),
    ("panda.urdf", "flange", [0.02, -0.01, 0.1]),
    ("ur5.urdf", "flange", [0.0, 0.05, 0.08]),
];

fn zero_gravity(model: Model) -> Model {
    model.with_gravity_acceleration(Vector3::zeros()).unwrap()
}

fn random_unit<R: UniformSource>(rng: &mut R) -> Vector3<f64> {
    loop {
        let v = Vector3::new(
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        );
        let n = v.norm();
        if n > 0.1 && n <= 1.0 {
            return v / n;
        }
    }
}

/// The basic Jacobian (6 × n) of `offset` in `frame` at q, and the dense Λ0⁻¹ = J0 A⁻¹ J0ᵀ with
/// A⁻¹ from nalgebra's LU inverse of the CRBA matrix.
fn dense_reference(
    model: &Model,
    frame: FrameId,
    offset: &Vector3<f64>,
    q: &[f64],
) -> (DMatrix<f64>, Matrix6<f64>) {
    let mut data = model.create_data();
    let f = model.frame(frame).unwrap();
    let in_body = f.placement.transform_point(offset);
    let j = point_jacobian(model, &mut data, q, f.body, &in_body).unwrap();
    let j = DMatrix::from_column_slice(6, model.dof(), j.as_slice());
    let a = mass_matrix(model, &mut data, q).unwrap().clone();
    let a_inv = a.try_inverse().unwrap();
    let l = &j * a_inv * j.transpose();
    (j, Matrix6::from_fn(|r, c| l[(r, c)]))
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Starting from rest without gravity, Γ = J_vᵀ u (a unit force along u at the point)
/// accelerates the point along u by 1/m_u (§6.2), Γ = J_ωᵀ u (a unit moment) about u by 1/I_u,
/// and Γ = J0ᵀ w along the unit 6-vector w by 1/σ_w (eq. 6.5); q̈ from the ABA, which never
/// forms A.
#[test]
fn effective_mass_and_inertia_are_the_responses_to_unit_force_and_moment() {
    let mut rng = XorShift64Star(0x1e47_1a10_0000_0001);
    for (file, frame, offset) in ARMS {
        let model = zero_gravity(load_model_file(file));
        let n = model.dof();
        let id = model.frame_id(frame).unwrap();
        let offset = Vector3::from(offset);
        let mut props = InertialProperties::new(&model, id)
            .unwrap()
            .with_point(offset)
            .unwrap();
        let mut data = model.create_data();
        let mut worst: f64 = 0.0;
        for _ in 0..20 {
            let q = rng.vector(n, 2.5);
            props
                .update_from_configuration(&model, &mut data, &q)
                .unwrap();
            let (j, _) = dense_reference(&model, id, &offset, &q);
            let u = random_unit(&mut rng);
            let w = {
                let w = Vector6::from_fn(|_, _| rng.uniform(-1.0, 1.0));
                w / w.norm()
            };
            let cases = [
                (
                    Vector6::new(u.x, u.y, u.z, 0.0, 0.0, 0.0),
                    props.effective_mass(&u),
                ),
                (
                    Vector6::new(0.0, 0.0, 0.0, u.x, u.y, u.z),
                    props.effective_inertia(&u),
                ),
                (w, props.effective_inertial_property(&w)),
            ];
            for (wrench, value) in cases {
                let value = value.unwrap();
                let tau: Vec<f64> = (0..n)
                    .map(|c| (0..6).map(|r| j[(r, c)] * wrench[r]).sum())
                    .collect();
                let qdd = forward_dynamics(&model, &mut data, &q, &vec![0.0; n], &tau)
                    .unwrap()
                    .clone();
                let acceleration =
                    (&j * qdd).dot(&nalgebra::DVector::from_row_slice(wrench.as_slice()));
                let e = relative(acceleration, 1.0 / value);
                worst = worst.max(e);
                assert!(
                    e <= 1e-12,
                    "{file}: response {acceleration} vs 1/value {}",
                    1.0 / value
                );
            }
        }
        eprintln!("{file}: worst relative |wᵀ J0 q̈ − 1/σ| = {worst:.1e}");
    }
}

/// Λ0⁻¹ and its blocks from the LᵀDL factor (after the full joint-space update, and after
/// CRBA + LᵀDL only) and from the O(n) recursion, against J0 A⁻¹ J0ᵀ with a dense inverse; Λ_v,
/// Λ_ω and Λ0 against dense inverses of the reference blocks.
#[test]
fn blocks_match_dense_references_on_random_states() {
    let mut rng = XorShift64Star(0xb10c_5000_0000_0003);
    for (file, frame, offset) in ARMS {
        let model = load_model_file(file);
        let n = model.dof();
        let id = model.frame_id(frame).unwrap();
        for offset in [Vector3::zeros(), Vector3::from(offset)] {
            let mut props = InertialProperties::new(&model, id)
                .unwrap()
                .with_point(offset)
                .unwrap();
            let mut data = model.create_data();
            for _ in 0..20 {
                let q = rng.vector(n, 3.0);
                let (_, reference) = dense_reference(&model, id, &offset, &q);
                let scale = reference.amax();
                let check = |props: &InertialProperties, path: &str| {
                    let l = props.inertia_inverse();
                    let e = (l - reference).amax() / scale;
                    assert!(e <= 1e-11, "{file} {path}: |Λ0⁻¹ − dense| / max = {e:e}");
                    let blocks = [
                        (props.linear_inertia_inverse(), (0, 0)),
                        (props.angular_inertia_inverse(), (3, 3)),
                        (props.coupling(), (0, 3)),
                    ];
                    for (block, (r, c)) in blocks {
                        let want = reference.fixed_view::<3, 3>(r, c).into_owned();
                        let e = (block - want).amax() / scale;
                        assert!(e <= 1e-11, "{file} {path}: block ({r}, {c}) off by {e:e}");
                    }
                    for (block, (r, c)) in [(InertialBlock::Linear, 0), (InertialBlock::Angular, 3)]
                        .map(|(b, k)| (b, (k, k)))
                    {
                        let want = reference
                            .fixed_view::<3, 3>(r, c)
                            .into_owned()
                            .try_inverse()
                            .unwrap();
                        let got = props.block_inertia(block).unwrap();
                        let e = (got - want).amax() / want.amax();
                        assert!(e <= 1e-9, "{file} {path}: {block:?} inertia off by {e:e}");
                    }
                    let want = reference.try_inverse().unwrap();
                    let e = (props.inertia().unwrap() - want).amax() / want.amax();
                    assert!(e <= 1e-8, "{file} {path}: Λ0 off by {e:e}");
                };
                update_joint_space_model(&model, &mut data, &q, &vec![0.1; n]).unwrap();
                props.update(&model, &data).unwrap();
                check(&props, "update after update_joint_space_model");
                let mut fresh = model.create_data();
                mass_matrix(&model, &mut fresh, &q).unwrap();
                ltdl_factor(&model, &mut fresh).unwrap();
                props.update(&model, &fresh).unwrap();
                check(&props, "update after mass_matrix + ltdl_factor");
                let point = props.point();
                props
                    .update_from_configuration(&model, &mut data, &q)
                    .unwrap();
                check(&props, "update_from_configuration");
                assert!((props.point() - point).norm() <= 1e-14);
            }
        }
    }
}

/// The radius of the belted ellipsoid along u is m_u and that of the ellipsoid √m_u; each
/// belted vertex is w = ‖v‖ v of the ellipsoid vertex v along the same direction (Fig. 6.3),
/// satisfies (6.8) wᵀΛ⁻¹w/√(wᵀw) = 1, and maps back to the ellipsoid by v = w/√‖w‖ (the
/// substitution that gives (6.8); the notes' sentence says v/√(vᵀv), which does not).
#[test]
fn belted_ellipsoid_has_radius_m_u_and_the_ellipsoid_its_square_root() {
    let mut rng = XorShift64Star(0xbe17_0000_0000_0005);
    let grid = DirectionGrid::new(13, 25).unwrap();
    for (file, frame, _) in ARMS {
        let model = load_model_file(file);
        let id = model.frame_id(frame).unwrap();
        let mut props = InertialProperties::new(&model, id).unwrap();
        let mut data = model.create_data();
        let q = rng.vector(model.dof(), 2.0);
        props
            .update_from_configuration(&model, &mut data, &q)
            .unwrap();
        let centre = props.point();
        for block in [InertialBlock::Linear, InertialBlock::Angular] {
            let inverse = props.block_inverse(block);
            let mut plain = vec![Vector3::zeros(); grid.len()];
            let mut belted = vec![Vector3::zeros(); grid.len()];
            let mut values = vec![0.0; grid.len()];
            props
                .ellipsoid(block, EllipsoidKind::Ellipsoid, &grid, 1.0, &mut plain)
                .unwrap();
            props
                .ellipsoid(block, EllipsoidKind::Belted, &grid, 1.0, &mut belted)
                .unwrap();
            props.sphere_map(block, &grid, &mut values).unwrap();
            for k in 0..grid.len() {
                let u = grid.directions()[k];
                let m = match block {
                    InertialBlock::Linear => props.effective_mass(&u),
                    InertialBlock::Angular => props.effective_inertia(&u),
                }
                .unwrap();
                assert!(relative(values[k], m) <= 1e-15);
                let v = plain[k] - centre;
                let w = belted[k] - centre;
                assert!(
                    relative(w.norm(), m) <= 1e-12,
                    "belted radius {} vs m_u {m}",
                    w.norm()
                );
                assert!(relative(v.norm(), m.sqrt()) <= 1e-12);
                assert!((w.normalize() - u).norm() <= 1e-12 && (v.normalize() - u).norm() <= 1e-12);
                assert!((w - v * v.norm()).norm() <= 1e-12 * w.norm(), "w = ‖v‖ v");
                assert!((v.dot(&(inverse * v)) - 1.0).abs() <= 1e-12, "vᵀΛ⁻¹v = 1");
                let eq_6_8 = w.dot(&(inverse * w)) / w.dot(&w).sqrt();
                assert!((eq_6_8 - 1.0).abs() <= 1e-12, "(6.8): {eq_6_8}");
                let back = w / w.norm().sqrt();
                assert!((back - v).norm() <= 1e-12 * v.norm());
            }
            // Scaled: the vertices scale about the centre.
            let mut scaled = vec![Vector3::zeros(); grid.len()];
            props
                .ellipsoid(block, EllipsoidKind::Belted, &grid, 0.01, &mut scaled)
                .unwrap();
            for k in 0..grid.len() {
                let d = belted[k] - centre;
                assert!(((scaled[k] - centre) - d * 0.01).norm() <= 1e-14 * (1.0 + d.norm()));
            }
        }
    }
}

/// The principal axes bound the sphere map, and a fine map reaches them; m_u at the principal
/// directions is the principal value; random directions lie in between.
#[test]
fn principal_axes_are_the_extremes_of_the_sphere_map() {
    let mut rng = XorShift64Star(0xe47e_0000_0000_0007);
    let grid = DirectionGrid::new(181, 361).unwrap();
    let mut values = vec![0.0; grid.len()];
    for (file, frame, offset) in ARMS {
        let model = load_model_file(file);
        let id = model.frame_id(frame).unwrap();
        let mut props = InertialProperties::new(&model, id)
            .unwrap()
            .with_point(Vector3::from(offset))
            .unwrap();
        let mut data = model.create_data();
        for _ in 0..3 {
            let q = rng.vector(model.dof(), 2.5);
            props
                .update_from_configuration(&model, &mut data, &q)
                .unwrap();
            for block in [InertialBlock::Linear, InertialBlock::Angular] {
                let axes = props.principal_axes(block).unwrap();
                let (lo, lo_dir) = axes.minimum();
                let (hi, hi_dir) = axes.maximum();
                props.sphere_map(block, &grid, &mut values).unwrap();
                let map_lo = values.iter().copied().fold(f64::INFINITY, f64::min);
                let map_hi = values.iter().copied().fold(0.0, f64::max);
                assert!(map_lo >= lo * (1.0 - 1e-12) && map_hi <= hi * (1.0 + 1e-12));
                // 1° grid: the nearest grid direction is within δ = (√2/2)° of an axis, and
                // 1/m_u = λ_a cos²δ + λ_b sin²δ there, so the map misses the maximum by at most
                // (hi/lo − 1) δ² and the minimum by at most δ² (relative).
                let delta2 = (0.5f64.sqrt() * std::f64::consts::PI / 180.0).powi(2) * 1.01;
                assert!(
                    relative(map_lo, lo) <= delta2,
                    "{file} {block:?}: {map_lo} vs {lo}"
                );
                assert!(
                    relative(map_hi, hi) <= (hi / lo) * delta2,
                    "{file} {block:?}: {map_hi} vs {hi}"
                );
                let value = |u: &Vector3<f64>| match block {
                    InertialBlock::Linear => props.effective_mass(u).unwrap(),
                    InertialBlock::Angular => props.effective_inertia(u).unwrap(),
                };
                for k in 0..3 {
                    let e = axes.directions.column(k).into_owned();
                    assert!(relative(value(&e), axes.values[k]) <= 1e-12);
                }
                assert!(relative(value(&lo_dir), lo) <= 1e-12);
                assert!(relative(value(&hi_dir), hi) <= 1e-12);
                assert!(
                    (axes.directions.transpose() * axes.directions - Matrix3::identity()).amax()
                        <= 1e-12
                );
                for _ in 0..50 {
                    let m = value(&random_unit(&mut rng));
                    assert!(m >= lo * (1.0 - 1e-12) && m <= hi * (1.0 + 1e-12));
                }
            }
        }
    }
}

/// Corke's PUMA 560 (RTB-python `test_inertia_x`: Λ0(qn) of the DH frame-6 origin, the
/// `flange` frame here, [v; ω] in the base frame, as in `tests/puma560_published.rs` and
/// `operational_published.rs`): our Λ0 = (Λ0⁻¹)⁻¹ to 1.5e-4 absolute (1e-4 of model agreement
/// plus the 4-decimal rounding), and m_u, I_u and the extreme effective masses derived from the
/// published matrix (its inverse's blocks) to 5e-4 relative.
#[test]
fn puma_inertia_at_qn_matches_robotics_toolbox_and_gives_its_effective_masses() {
    let published = Matrix6::from_row_slice(&[
        17.2954, -2.7542, -9.6233, -0.0, 0.2795, 0.0, //
        -2.7542, 12.1909, 1.2459, -0.3254, -0.0703, -0.9652, //
        -9.6233, 1.2459, 13.3348, -0.0, 0.2767, -0.0, //
        -0.0, -0.3254, -0.0, 0.1941, 0.0, 0.1941, //
        0.2795, -0.0703, 0.2767, 0.0, 0.1713, 0.0, //
        0.0, -0.9652, -0.0, 0.1941, 0.0, 0.5791,
    ]);
    let model = load_model_file("puma560_corke.urdf");
    let id = model.frame_id("flange").unwrap();
    let mut props = InertialProperties::new(&model, id).unwrap();
    let mut data = model.create_data();
    props
        .update_from_configuration(&model, &mut data, &QN)
        .unwrap();
    let ours = props.inertia().unwrap();
    let e = (ours - published).amax();
    eprintln!("PUMA Λ0(qn): max |ours − published| = {e:.2e}");
    assert!(e <= 1.5e-4, "Λ0(qn) off by {e:e}\n{ours:.4}");
    let published_inverse = published.try_inverse().unwrap();
    let pv = published_inverse.fixed_view::<3, 3>(0, 0).into_owned();
    let pw = published_inverse.fixed_view::<3, 3>(3, 3).into_owned();
    let mut rng = XorShift64Star(0x9a11_0000_0000_0009);
    let mut worst: f64 = 0.0;
    let mut directions = vec![Vector3::x(), Vector3::y(), Vector3::z()];
    directions.extend((0..20).map(|_| random_unit(&mut rng)));
    for u in &directions {
        let m = props.effective_mass(u).unwrap();
        let m_pub = effective_mass_from_inverse(&pv, u).unwrap();
        let i = props.effective_inertia(u).unwrap();
        let i_pub = effective_mass_from_inverse(&pw, u).unwrap();
        worst = worst.max(relative(m, m_pub)).max(relative(i, i_pub));
        assert!(
            relative(m, m_pub) <= 5e-4,
            "m_u {m} vs published {m_pub} along {u:?}"
        );
        assert!(
            relative(i, i_pub) <= 5e-4,
            "I_u {i} vs published {i_pub} along {u:?}"
        );
    }
    let ours_axes = props.principal_axes(InertialBlock::Linear).unwrap();
    let pub_axes = principal_axes_from_inverse(&pv).unwrap();
    for k in 0..3 {
        assert!(relative(ours_axes.values[k], pub_axes.values[k]) <= 5e-4);
    }
    eprintln!(
        "PUMA m_u(qn): worst relative deviation from the published-derived values {worst:.1e}; \
         m_x = {:.4}, m_y = {:.4}, m_z = {:.4} kg, extremes {:.4} .. {:.4} kg",
        props.effective_mass(&Vector3::x()).unwrap(),
        props.effective_mass(&Vector3::y()).unwrap(),
        props.effective_mass(&Vector3::z()).unwrap(),
        ours_axes.values[0],
        ours_axes.values[2],
    );
}

/// Λ_v is the inverse of the linear block of Λ0⁻¹, not the linear block of Λ0: m_u(Λ_v) ≤
/// uᵀ Λ_v u ≤ uᵀ [Λ0]_vv u (Cauchy–Schwarz, then the Schur complement; module docs), strictly
/// when the translation and rotation couple.
#[test]
fn effective_mass_is_bounded_by_the_linear_block_of_lambda0() {
    let mut rng = XorShift64Star(0x5c40_0000_0000_000b);
    for (file, frame, offset) in ARMS {
        let model = load_model_file(file);
        let id = model.frame_id(frame).unwrap();
        let mut props = InertialProperties::new(&model, id)
            .unwrap()
            .with_point(Vector3::from(offset))
            .unwrap();
        let mut data = model.create_data();
        let mut strict = 0;
        for _ in 0..20 {
            let q = rng.vector(model.dof(), 2.5);
            props
                .update_from_configuration(&model, &mut data, &q)
                .unwrap();
            let lambda0 = props.inertia().unwrap();
            let lambda_v = props.linear_inertia().unwrap();
            let u = random_unit(&mut rng);
            let m = props.effective_mass(&u).unwrap();
            let block = u.dot(&(lambda0.fixed_view::<3, 3>(0, 0) * u));
            let position_task = u.dot(&(lambda_v * u));
            assert!(
                m <= position_task * (1.0 + 1e-12),
                "{file}: m_u {m} > uᵀΛ_v u {position_task}"
            );
            assert!(
                position_task <= block * (1.0 + 1e-12),
                "{file}: uᵀΛ_v u {position_task} > uᵀ[Λ0]_vv u {block}"
            );
            if m < 0.99 * block {
                strict += 1;
            }
        }
        assert!(
            strict > 10,
            "{file}: the bound should be strict at most states ({strict}/20)"
        );
    }
}

#[test]
fn bad_input_gives_typed_errors() {
    let model = load_model_file("panda.urdf");
    let n = model.dof();
    let id = model.frame_id("flange").unwrap();
    assert!(matches!(
        model.frame_id("nope"),
        Err(OscError::UnknownFrame(_))
    ));
    assert!(matches!(
        InertialProperties::new(&model, FrameId(10_000)),
        Err(OscError::IndexOutOfRange { .. })
    ));
    let base = model
        .frames()
        .iter()
        .position(|f| f.body.is_none())
        .expect("a base frame");
    assert!(matches!(
        InertialProperties::new(&model, FrameId(base)),
        Err(OscError::InvalidArgument {
            argument: "frame",
            ..
        })
    ));
    assert!(matches!(
        InertialProperties::new(&model, id)
            .unwrap()
            .with_point(Vector3::new(f64::NAN, 0.0, 0.0)),
        Err(OscError::NonFinite {
            argument: "point",
            ..
        })
    ));
    let mut props = InertialProperties::new(&model, id).unwrap();
    let mut data = model.create_data();
    assert!(matches!(
        props.update_from_configuration(&model, &mut data, &vec![0.0; n + 1]),
        Err(OscError::DimensionMismatch { argument: "q", .. })
    ));
    let mut q = vec![0.3; n];
    q[2] = f64::INFINITY;
    assert!(matches!(
        props.update_from_configuration(&model, &mut data, &q),
        Err(OscError::NonFinite { argument: "q", .. })
    ));
    let other = load_model_file("ur5.urdf");
    let mut other_data = other.create_data();
    assert!(matches!(
        props.update_from_configuration(&model, &mut other_data, &[0.3; 7][..n]),
        Err(OscError::WorkspaceMismatch { .. })
    ));
    assert!(matches!(
        props.update(&model, &other_data),
        Err(OscError::WorkspaceMismatch { .. })
    ));
    props
        .update_from_configuration(&model, &mut data, &vec![0.3; n])
        .unwrap();
    assert!(matches!(
        props.effective_mass(&Vector3::zeros()),
        Err(OscError::InvalidArgument {
            argument: "direction",
            ..
        })
    ));
    assert!(matches!(
        props.effective_inertia(&Vector3::new(0.0, f64::NAN, 1.0)),
        Err(OscError::NonFinite {
            argument: "direction",
            ..
        })
    ));
    assert!(matches!(
        props.effective_inertial_property(&Vector6::zeros()),
        Err(OscError::InvalidArgument { .. })
    ));
    // A singular block: no acceleration along z, the effective mass is unbounded.
    let singular = Matrix3::from_diagonal(&Vector3::new(2.0, 1.0, 0.0));
    assert!(matches!(
        effective_mass_from_inverse(&singular, &Vector3::z()),
        Err(OscError::SingularMatrix { .. })
    ));
    assert!(matches!(
        principal_axes_from_inverse(&singular),
        Err(OscError::SingularMatrix { .. })
    ));
    assert!(
        (effective_mass_from_inverse(&singular, &Vector3::new(2.0, 0.0, 0.0)).unwrap() - 0.5).abs()
            < 1e-15
    );
    assert!(matches!(
        effective_mass_from_inverse(&Matrix3::from_element(f64::NAN), &Vector3::x()),
        Err(OscError::NonFinite {
            argument: "inverse",
            ..
        })
    ));
    assert!(matches!(
        DirectionGrid::new(1, 10),
        Err(OscError::InvalidArgument {
            argument: "rows",
            ..
        })
    ));
    assert!(matches!(
        DirectionGrid::new(5, 2),
        Err(OscError::InvalidArgument {
            argument: "cols",
            ..
        })
    ));
    let grid = DirectionGrid::new(5, 7).unwrap();
    let mut out = vec![Vector3::zeros(); grid.len() - 1];
    assert!(matches!(
        props.ellipsoid(
            InertialBlock::Linear,
            EllipsoidKind::Belted,
            &grid,
            1.0,
            &mut out
        ),
        Err(OscError::DimensionMismatch { .. })
    ));
    let mut out = vec![Vector3::zeros(); grid.len()];
    for scale in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            props.ellipsoid(
                InertialBlock::Linear,
                EllipsoidKind::Belted,
                &grid,
                scale,
                &mut out
            ),
            Err(OscError::InvalidArgument {
                argument: "scale",
                ..
            })
        ));
    }
    let mut map = vec![0.0; 3];
    assert!(matches!(
        sphere_map(&singular, &grid, &mut map),
        Err(OscError::DimensionMismatch { .. })
    ));
    // The PUMA at its wrist singularity qz (q5 = 0): Λ0⁻¹ exists, Λ0 does not.
    let puma = load_model_file("puma560_corke.urdf");
    let mut props = InertialProperties::new(&puma, puma.frame_id("flange").unwrap()).unwrap();
    let mut data = puma.create_data();
    props
        .update_from_configuration(&puma, &mut data, &[0.0; 6])
        .unwrap();
    assert!(matches!(
        props.inertia(),
        Err(OscError::SingularMatrix { .. })
    ));
    assert!(props.effective_mass(&Vector3::x()).unwrap().is_finite());
}

#[test]
fn updates_and_queries_do_not_allocate() {
    let model = load_model_file("panda.urdf");
    let n = model.dof();
    let id = model.frame_id("flange").unwrap();
    let mut props = InertialProperties::new(&model, id)
        .unwrap()
        .with_point(Vector3::new(0.0, 0.0, 0.1))
        .unwrap();
    let mut data = model.create_data();
    let q = vec![0.4; n];
    let qd = vec![0.1; n];
    let grid = DirectionGrid::new(19, 37).unwrap();
    let mut vertices = vec![Vector3::zeros(); grid.len()];
    let mut values = vec![0.0; grid.len()];
    let u = Vector3::new(0.3, -0.2, 0.9);
    let mut sink = 0.0;
    let count = allocations_after_warm_up(|| {
        update_joint_space_model(&model, &mut data, &q, &qd).unwrap();
        props.update(&model, &data).unwrap();
        sink += props.effective_mass(&u).unwrap();
        mass_matrix(&model, &mut data, &q).unwrap();
        ltdl_factor(&model, &mut data).unwrap();
        props.update(&model, &data).unwrap();
        props
            .update_from_configuration(&model, &mut data, &q)
            .unwrap();
        sink += props.effective_mass(&u).unwrap();
        sink += props.effective_inertia(&u).unwrap();
        sink += props
            .effective_inertial_property(&Vector6::repeat(1.0))
            .unwrap();
        sink += props.principal_axes(InertialBlock::Linear).unwrap().values[0];
        sink += props.linear_inertia().unwrap()[(0, 0)];
        sink += props.angular_inertia().unwrap()[(0, 0)];
        sink += props.inertia().unwrap()[(0, 0)];
        props
            .sphere_map(InertialBlock::Angular, &grid, &mut values)
            .unwrap();
        props
            .ellipsoid(
                InertialBlock::Linear,
                EllipsoidKind::Belted,
                &grid,
                0.01,
                &mut vertices,
            )
            .unwrap();
    });
    assert_eq!(count, 0, "allocations in the inertial-properties cycle");
    assert!(sink.is_finite());
}

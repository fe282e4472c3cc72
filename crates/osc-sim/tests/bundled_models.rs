//! `osc_sim::models`: every bundled model loads, is the model of its file in the repository's
//! `models/` directory (same joints, frames and A(q) bit for bit), and an unknown name is an
//! error.

use std::path::Path;

use osc_core::Model;
use osc_core::dynamics::mass_matrix;
use osc_sim::SimError;
use osc_sim::models;

fn from_file(file: &str) -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../models")
        .join(file);
    Model::from_urdf_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn every_bundled_model_is_the_model_of_its_file() {
    for bundled in &osc_models::MODELS {
        let model = models::load(bundled.name).unwrap();
        let file = from_file(bundled.file);
        assert_eq!(model.dof(), file.dof(), "{}", bundled.name);
        assert_eq!(
            model.joint_names().collect::<Vec<_>>(),
            file.joint_names().collect::<Vec<_>>(),
            "{}",
            bundled.name
        );
        assert_eq!(model.name(), file.name());
        let (mut da, mut db) = (model.create_data(), file.create_data());
        let q: Vec<f64> = (0..model.dof()).map(|i| 0.3 - 0.17 * i as f64).collect();
        let a = mass_matrix(&model, &mut da, &q).unwrap().clone_owned();
        let b = mass_matrix(&file, &mut db, &q).unwrap().clone_owned();
        assert_eq!(a, b, "{}: A(q) differs", bundled.name);
        assert!(a.amax() > 0.0);
    }
}

#[test]
fn the_named_loaders_are_the_lookup() {
    let expected = [
        (
            models::puma560 as fn() -> osc_sim::Result<Model>,
            "puma560",
            6,
        ),
        (models::puma560_corke, "puma560_corke", 6),
        (models::panda, "panda", 7),
        (models::panda_nohand, "panda_nohand", 7),
        (models::ur5, "ur5", 6),
        (models::planar_3r, "planar_3r", 3),
        (models::rp_manipulator, "rp_manipulator", 2),
        (models::macro_mini, "macro_mini", 3),
        (models::puma560_gantry, "puma560_gantry", 8),
        (models::branching_test, "branching_test", 5),
    ];
    assert_eq!(expected.len(), osc_models::NAMES.len());
    for (load, name, dof) in expected {
        let model = load().unwrap();
        assert_eq!(model.dof(), dof, "{name}");
        assert_eq!(model.name(), models::load(name).unwrap().name());
    }
    assert!(models::panda().unwrap().frame_id("hand_tcp").is_ok());
}

#[test]
fn an_unknown_name_is_an_error_that_lists_the_names() {
    match models::load("puma") {
        Err(SimError::InvalidParameter { name, reason }) => {
            assert_eq!(name, "name");
            assert!(reason.contains("\"puma\""), "{reason}");
            for n in osc_models::NAMES {
                assert!(reason.contains(n), "{reason}");
            }
        }
        other => panic!("{other:?}"),
    }
}

//! The embedded texts are the files of this directory, every URDF file is bundled exactly
//! once, and the lookups find each model by its name and file.

use std::collections::BTreeSet;
use std::path::Path;

use osc_models::{MODELS, NAMES, find, find_file, reference, urdf};

fn dir() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn every_embedded_text_is_its_file_byte_for_byte() {
    for m in &MODELS {
        let on_disk = std::fs::read_to_string(dir().join(m.file)).expect(m.file);
        assert_eq!(m.urdf, on_disk, "{} ({})", m.name, m.file);
        assert!(m.urdf.starts_with("<?xml"), "{}", m.file);
        assert!(m.urdf.contains("<robot name="), "{}", m.file);
        assert!(m.urdf.trim_end().ends_with("</robot>"), "{}", m.file);
        assert!(m.description.len() > 20, "{}", m.name);
    }
    for (text, file) in [
        (reference::PUMA560_JSON, "reference/puma560.json"),
        (
            reference::REDUNDANT_7DOF_JSON,
            "reference/redundant_7dof.json",
        ),
    ] {
        assert_eq!(
            text,
            std::fs::read_to_string(dir().join(file)).unwrap(),
            "{file}"
        );
    }
}

#[test]
fn every_urdf_file_of_the_directory_is_bundled_once() {
    let on_disk: BTreeSet<String> = std::fs::read_dir(dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|f| f.ends_with(".urdf"))
        .collect();
    let bundled: BTreeSet<String> = MODELS.iter().map(|m| m.file.to_string()).collect();
    assert_eq!(bundled.len(), MODELS.len(), "a file is bundled twice");
    assert_eq!(on_disk, bundled);
    let names: BTreeSet<&str> = NAMES.iter().copied().collect();
    assert_eq!(names.len(), NAMES.len(), "a name is used twice");
}

#[test]
fn lookups_find_each_model_by_name_and_file() {
    assert_eq!(NAMES.len(), 10);
    for (m, name) in MODELS.iter().zip(NAMES) {
        assert_eq!(m.name, name);
        assert_eq!(urdf(name), Some(m.urdf));
        assert_eq!(find(name), Some(m));
        assert_eq!(find_file(m.file), Some(m));
    }
    assert_eq!(urdf("puma560"), Some(osc_models::PUMA560_AKB));
    assert_eq!(find_file("puma560_akb.urdf").unwrap().name, "puma560");
    for missing in ["", "Panda", "panda.urdf", "puma560_akb"] {
        assert_eq!(urdf(missing), None, "{missing:?}");
    }
    assert_eq!(find_file("panda"), None);
}

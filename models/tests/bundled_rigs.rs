//! The bundled rig descriptions are the files of `rigs/`, each bundled once under its own
//! `name`, and each names only bundled models.

use std::collections::BTreeSet;
use std::path::Path;

use osc_models::{RIGS, rig};

#[test]
fn every_rig_file_is_bundled_once_under_its_name() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = BTreeSet::new();
    for r in &RIGS {
        let on_disk = std::fs::read_to_string(dir.join(r.file)).expect(r.file);
        assert_eq!(r.json, on_disk, "{}", r.file);
        assert!(
            r.json.contains(&format!("\"name\": \"{}\"", r.name)),
            "{}",
            r.name
        );
        assert_eq!(rig(r.name), Some(r.json));
        assert!(files.insert(r.file));
        for model in r.json.split("\"model\": \"").skip(1) {
            let name = &model[..model.find('"').unwrap()];
            assert!(osc_models::urdf(name).is_some(), "{}: model {name}", r.name);
        }
    }
    let on_disk: BTreeSet<String> = std::fs::read_dir(dir.join("rigs"))
        .unwrap()
        .map(|e| format!("rigs/{}", e.unwrap().file_name().to_string_lossy()))
        .filter(|f| f.ends_with(".json"))
        .collect();
    assert_eq!(on_disk, files.iter().map(|f| f.to_string()).collect());
    assert!(rig("no such rig").is_none());
}

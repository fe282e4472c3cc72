//! The robot description files of the workspace's `models/` directory.

use std::path::{Path, PathBuf};

use osc_core::Model;

/// The workspace's `models/` directory.
pub fn models_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models")
}

/// `models/<name>`, failing with a clear message when the file is missing.
pub fn model_path(name: &str) -> PathBuf {
    let path = models_dir().join(name);
    assert!(path.exists(), "model file {} is missing", path.display());
    path
}

/// Loads `models/<name>` (URDF), failing with a clear message when it is missing or invalid.
pub fn load_model_file(name: &str) -> Model {
    let path = model_path(name);
    Model::from_urdf_file(&path).unwrap_or_else(|e| panic!("loading {}: {e}", path.display()))
}

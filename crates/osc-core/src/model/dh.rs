//! Modified DH builder (placeholder, being written).

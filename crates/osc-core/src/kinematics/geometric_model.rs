//! x = G(q) (placeholder, being written).

//! Christoffel symbols (placeholder, being written).

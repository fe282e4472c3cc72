//! Chapter 7 of the notes: macro/mini manipulators, and their dextrous dynamic coordination (§7.3).

mod coordination;

pub use coordination::{DextrousCoordination, NullSpaceGradient};

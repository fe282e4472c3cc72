//! Joint-space control (§3.1.3 and §3.3 of the notes).

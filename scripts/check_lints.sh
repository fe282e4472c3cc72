#!/usr/bin/env bash
# No panic paths in the library code of osc-core and osc-sim (issue 14, part 3): clippy with
# `unwrap_used`, `expect_used` and `panic` denied (the crates' lib.rs deny them outside tests;
# this runs the check). `indexing_slicing` is not enforced: the hot paths index preallocated
# buffers whose sizes the Model/Data split fixes, and every public entry point checks the sizes
# of its arguments first (typed `DimensionMismatch`). Run from anywhere in the repository.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo clippy -p osc-core -p osc-sim --lib --no-deps -- \
    -D clippy::unwrap_used -D clippy::expect_used -D clippy::panic -A clippy::all
echo "lint checks passed"

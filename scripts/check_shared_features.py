#!/usr/bin/env python3
"""Checks that the README's two builds share their dependencies' artifacts.

`cargo run --release --example puma_demo` builds the facade `osc` with its dev-dependencies;
`pip install ./crates/osc-py` builds `osc-py` alone (maturin, release profile). Cargo reuses an
artifact only when the package is built with the same feature set in both, so every package the
two graphs have in common must resolve to the same features (for the target and for build
scripts / proc-macros alike). A difference anywhere makes that package and every package above
it compile twice. Prints the differences and exits 1 if there are any.

Usage: python3 scripts/check_shared_features.py   (from anywhere in the repository)
"""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def features(package: str, edges: str) -> dict:
    """package name+version -> set of feature lists it is built with (host and target)."""
    out = subprocess.run(
        ["cargo", "tree", "-p", package, "-e", edges, "--prefix", "none", "-f", "{p}|{f}"],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    found: dict = {}
    for line in out.splitlines():
        line = line.removesuffix(" (*)")
        if "|" not in line:
            continue
        pkg, feats = line.split("|", 1)
        name = " ".join(pkg.split()[:2])  # drop the path of workspace members
        found.setdefault(name, set()).add(feats)
    return found


def main() -> int:
    demo = features("osc", "normal,build,dev")
    wheel = features("osc-py", "normal,build")
    shared = sorted(set(demo) & set(wheel))
    differ = [p for p in shared if demo[p] != wheel[p]]
    for p in differ:
        print(f"{p}\n    demo (osc + dev-deps): {sorted(demo[p])}\n    wheel (osc-py):        {sorted(wheel[p])}")
    print(
        f"{len(shared)} packages shared by the demo and the wheel builds, "
        f"{len(differ)} with different features"
    )
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())

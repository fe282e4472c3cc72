#!/usr/bin/env bash
# The crates work outside this repository (`cargo add osc`):
#   1. the library code of the published crates reads or includes no path outside its own crate
#      directory (include_str!/include_bytes! of `../`, CARGO_MANIFEST_DIR);
#   2. `cargo package` of osc-models, osc-core, osc-sim and osc succeeds, verify build included
#      (cargo packages them together and verifies each against the others' local packages, so
#      no crate needs to be on crates.io first), and the models crate ships no Python scripts;
#   3. `cargo publish --dry-run` of the same crates (in dependency order, the same way);
#   4. the builds without default features: osc-sim without rapier, the facade `osc` as
#      osc-core alone (checked in its dependency tree), and osc-sim's tests without rapier.
# Run from anywhere in the repository; prints one line per check and exits non-zero on the
# first failure.
set -euo pipefail
cd "$(dirname "$0")/.."

CRATES=(osc-models osc-core osc-sim osc)
# Directories whose `src/` is the library code of each published crate.
DIRS=(models crates/osc-core crates/osc-sim .)
# Library files that still read the repository at run time or in a doc test. Each entry is
# to be removed when the file is switched to osc-models; a listed file that no longer matches
# fails the check, so that the list only shrinks.
KNOWN=()
PACKAGES=()
for c in "${CRATES[@]}"; do PACKAGES+=(-p "$c"); done

step() { printf '\n== %s\n' "$*"; }

step "1. library code reads no path outside its crate"
python3 - "${KNOWN[@]}" -- "${DIRS[@]}" <<'PY'
# include_str!/include_bytes! must resolve inside the crate's directory (they are resolved
# relative to the including file); CARGO_MANIFEST_DIR in library code is the build machine's
# source directory, which an installed crate does not have.
import re, sys
from pathlib import Path
args = sys.argv[1:]
split = args.index("--")
known, dirs = set(args[:split]), args[split + 1:]
include = re.compile(r'include_(?:str|bytes)!\(\s*"([^"]+)"')
bad, matched = [], set()
for d in dirs:
    crate = Path(d).resolve()
    for f in sorted((crate / "src").rglob("*.rs")):
        rel = f.relative_to(Path.cwd().resolve()).as_posix() if Path.cwd().resolve() in f.parents else f.as_posix()
        for n, line in enumerate(f.read_text(encoding="utf-8").splitlines(), 1):
            where = f"{rel}:{n}: {line.strip()}"
            hits = []
            if "CARGO_MANIFEST_DIR" in line:
                hits.append("CARGO_MANIFEST_DIR")
            for target in include.findall(line):
                resolved = (f.parent / target).resolve()
                if crate not in resolved.parents:
                    hits.append(f"includes {resolved}")
            if not hits:
                continue
            if rel in known:
                matched.add(rel)
                print(f"known, to be switched to osc-models: {where}")
            else:
                bad.append(f"{where} ({', '.join(hits)})")
for line in bad:
    print(f"reads outside the crate: {line}")
for rel in sorted(known - matched):
    print(f"{rel} no longer reads outside its crate: remove it from KNOWN in check_packaging.sh")
sys.exit(1 if bad or known - matched else 0)
PY

step "2. cargo package ${CRATES[*]} (with the verify build)"
# The verify build unpacks each local package into cargo's source cache under a directory
# named by the crate and version only, and reuses an existing one: a copy left by an earlier
# run of this script (same version, older code) would be built instead of the new package.
# Our crates are not on crates.io, so every unpacked copy of them is such a leftover. Likewise
# the verify builds' target directory keeps the unpacked crates' builds, judged fresh by file
# times that unpacking does not renew: the verify builds (steps 2 and 3) get a target
# directory of their own, emptied here.
cargo_home=${CARGO_HOME:-$HOME/.cargo}
for c in "${CRATES[@]}"; do
    rm -rf "$cargo_home"/registry/src/*/"$c"-[0-9]* "$cargo_home"/registry/cache/*/"$c"-[0-9]*.crate
done
target_dir=$(cargo metadata --format-version 1 --no-deps |
    python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')
verify_target="$target_dir/packaging"
rm -rf "$verify_target" "$target_dir/package"
export CARGO_TARGET_DIR="$verify_target"
cargo package --allow-dirty "${PACKAGES[@]}"
listing=$(cargo package --allow-dirty --list -p osc-models)
if grep -E '\.py$' <<<"$listing"; then
    echo "osc-models packages Python scripts"
    exit 1
fi
for urdf in models/*.urdf; do
    grep -qxF "${urdf#models/}" <<<"$listing" || { echo "osc-models misses ${urdf#models/}"; exit 1; }
done

step "3. cargo publish --dry-run ${CRATES[*]}"
cargo publish --dry-run --allow-dirty "${PACKAGES[@]}"

step "4. builds without default features"
export CARGO_TARGET_DIR="$target_dir"
cargo build -p osc-sim --no-default-features
cargo build -p osc --no-default-features
tree=$(cargo tree -p osc --no-default-features -e normal --prefix none)
if grep -E '^(osc-sim|rapier3d|rapier3d-f64|parry3d|parry3d-f64) ' <<<"$tree"; then
    echo "osc --no-default-features still depends on the simulator or rapier"
    exit 1
fi
grep -q '^osc-core ' <<<"$tree" || { echo "osc --no-default-features lacks osc-core"; exit 1; }
tree=$(cargo tree -p osc-sim --no-default-features -e normal --prefix none)
if grep -E '^(rapier3d|rapier3d-f64|parry3d|parry3d-f64) ' <<<"$tree"; then
    echo "osc-sim --no-default-features still depends on rapier"
    exit 1
fi
cargo test -p osc-sim --no-default-features --no-run

echo
echo "packaging checks passed"

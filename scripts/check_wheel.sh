#!/usr/bin/env bash
# The Python wheel works on its own:
#   1. the source tree is copied to a temporary directory and `pip wheel ./crates/osc-py` builds
#      there exactly one abi3 wheel (reusing this tree's target/ for the dependencies); the copy
#      is then deleted, so nothing the wheel might read from its build directory exists;
#   2. for CPython 3.10 and 3.13 (pyenv's, or $OSC_WHEEL_PYTHONS: a space-separated list of
#      interpreters; an absent version is skipped and said so): a fresh venv gets the wheel,
#      pytest and matplotlib, and the pytest suite runs from a temporary directory holding only
#      the tests and their data (tests, examples/python, models, README.md), so `import osc` is the
#      installed wheel and never crates/osc-py/python;
#   3. every function of osc.scenarios runs with its defaults (both force-control plants), each
#      reported with its outcome.
# Exits non-zero if the wheel is not a single abi3 wheel, a suite fails, a scenario fails, or no
# interpreter was found.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
work=$(mktemp -d "${TMPDIR:-/tmp}/osc-wheel.XXXXXX")
trap 'rm -rf "$work"' EXIT

echo "== 1. build the wheel from a copy of the source tree"
mkdir -p "$work/src" "$work/dist"
# Tracked and new (not ignored) files; files deleted but not yet committed are skipped.
git ls-files -z --cached --others --exclude-standard |
    while IFS= read -r -d '' f; do [[ -e $f ]] && printf '%s\0' "$f"; done |
    xargs -0 cp --parents -t "$work/src"
python3 -m venv "$work/build-venv"
start=$(date +%s)
CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$repo/target}" \
    "$work/build-venv/bin/pip" wheel --no-deps -q "$work/src/crates/osc-py" -w "$work/dist"
echo "built in $(( $(date +%s) - start )) s"
rm -rf "$work/src" "$work/build-venv"
shopt -s nullglob
wheels=("$work"/dist/*.whl)
shopt -u nullglob
if [[ ${#wheels[@]} != 1 ]]; then
    echo "expected one wheel, got: ${wheels[*]:-none}"
    exit 1
fi
wheel=${wheels[0]}
echo "wheel: $(basename "$wheel") ($(du -h "$wheel" | cut -f1))"
[[ $(basename "$wheel") == osc-*-cp310-abi3-*.whl ]] || { echo "not an abi3 wheel for CPython >= 3.10"; exit 1; }

# The tests and the data files they read, laid out as in the repository (conftest finds the
# repository root three levels above the tests); no Python package source.
mkdir -p "$work/tree/crates/osc-py" "$work/tree/examples"
cp -r crates/osc-py/tests "$work/tree/crates/osc-py/tests"
cp -r examples/python "$work/tree/examples/python"
mkdir -p "$work/tree/models"
cp models/*.urdf "$work/tree/models/"
cp -r models/reference "$work/tree/models/reference"
cp README.md "$work/tree/README.md"
find "$work/tree" -name __pycache__ -prune -exec rm -rf {} +

if [[ -n ${OSC_WHEEL_PYTHONS:-} ]]; then
    read -r -a pythons <<<"$OSC_WHEEL_PYTHONS"
else
    pythons=()
    for v in 3.10 3.13; do
        found=$(ls -d "$HOME"/.pyenv/versions/"$v".*/bin/python 2>/dev/null | sort -V | tail -n 1 || true)
        if [[ -n $found ]]; then
            pythons+=("$found")
        else
            echo "CPython $v: not installed under ~/.pyenv/versions, skipped"
        fi
    done
fi
[[ ${#pythons[@]} -gt 0 ]] || { echo "no interpreter to test the wheel with"; exit 1; }

failed=0
for py in "${pythons[@]}"; do
    version=$("$py" -c 'import sys; print("%d.%d.%d" % sys.version_info[:3])')
    echo
    echo "== 2. CPython $version ($py)"
    venv="$work/venv-$version"
    "$py" -m venv "$venv"
    "$venv/bin/pip" install -q "$wheel" pytest matplotlib
    (
        cd "$work/tree"
        "$venv/bin/python" - <<'PY'
import pathlib, osc
where = pathlib.Path(osc.__file__).resolve()
assert "site-packages" in where.parts, f"osc imported from {where}, not from the installed wheel"
print(f"osc {osc.__version__} from {where.parent}")
PY
        start=$(date +%s)
        if "$venv/bin/python" -m pytest crates/osc-py/tests -q -p no:cacheprovider; then
            echo "pytest on CPython $version: passed in $(( $(date +%s) - start )) s"
        else
            echo "pytest on CPython $version: FAILED"
            exit 1
        fi
    ) || failed=1

    echo
    echo "== 3. osc.scenarios on CPython $version"
    (
        cd "$work/tree"
        "$venv/bin/python" - <<'PY'
import sys, time
import osc.scenarios as s

calls = [(name, {}) for name in s.__all__ if name != "force_control"]
calls += [("force_control", {"backend": "compliant"}), ("force_control", {"backend": "rapier"})]
failures = 0
for name, kwargs in calls:
    label = name + ("(%s)" % ", ".join(f"{k}={v!r}" for k, v in kwargs.items()) if kwargs else "()")
    start = time.perf_counter()
    try:
        result = getattr(s, name)(**kwargs)
        print(f"ok    {label}: {result['summary']} [{time.perf_counter() - start:.1f} s]")
    except Exception as e:  # report every scenario, then fail
        failures += 1
        print(f"FAIL  {label}: {type(e).__name__}: {e}")
missing = set(s.__all__) - {name for name, _ in calls}
assert not missing, missing
print(f"{len(calls) - failures} passed, {failures} failed")
sys.exit(1 if failures else 0)
PY
    ) || failed=1
done
exit $failed

"""The array layer under stress (issue 14, part 7): every `osc.Model` method that takes a
configuration, with each of its vector arguments replaced by every input variant.

* Valid variants — int, bool, float32, big-endian, strided views, lists, tuples, object arrays
  of numbers — give the result of the same values as a float64 array.
* Invalid ones — complex, strings, object arrays holding None or text, 0-d, empty, (n, 1),
  (1, n), 10⁶-long arrays, NaN — raise `osc.OscError` naming the argument (never TypeError,
  ValueError, a panic or a wrong result).
* `out=` aliasing an input (`gravity_torques(q, out=q)`) gives the right result or an
  OscError, never a result computed from half-overwritten input.
"""

import numpy as np
import pytest

import osc

MODEL = osc.models.panda()
N = MODEL.dof
RNG = np.random.default_rng(5)
VECTORS = {
    "q": RNG.uniform(-1, 1, N),
    "qd": RNG.uniform(-1, 1, N),
    "qdd": RNG.uniform(-1, 1, N),
    "tau": RNG.uniform(-5, 5, N),
    "posture": RNG.uniform(-1, 1, N),
}
OTHER = {
    "frame": "flange",
    "u": np.array([1.0, 0.0, 0.0]),
    "w": np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
    "point": np.array([0.0, 0.0, 0.1]),
    "k_v": 10.0,
    "k_vq": 1.0,
    "stiffness": 10.0,
    "damping": 1.0,
}


def methods():
    out = []
    for name in sorted(dir(osc.Model)):
        f = getattr(osc.Model, name)
        sig = getattr(f, "__text_signature__", None) or ""
        if not sig.startswith("($self, q"):
            continue
        params = sig[len("($self, "):-1].split(", ")
        positional = []
        for p in params:
            if p == "*" or "=" in p:
                break
            positional.append(p)
        out.append((name, positional, "out=None" in sig))
    return out


METHODS = methods()


def call(name, args):
    return getattr(MODEL, name)(*args)


def arguments(positional, override=None):
    args = []
    for p in positional:
        if override and p == override[0]:
            args.append(override[1])
        elif p in VECTORS:
            args.append(VECTORS[p])
        else:
            args.append(OTHER[p])
    return args


def same(a, b):
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, (str, bool, type(None))):
        return a == b
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype.kind not in "fiub":
        return bool(np.all(a == b))
    return a.shape == b.shape and np.allclose(a, b, rtol=1e-12, atol=1e-12, equal_nan=True)


def valid_variants(v):
    return {
        "int": np.round(v * 3).astype(np.int64),
        "bool": v > 0,
        "float32": v.astype(np.float32),
        "big_endian": v.astype(">f8"),
        "strided": np.repeat(v, 2)[::2],
        "reversed_view": v[::-1].copy()[::-1],
        "list": list(v),
        "tuple": tuple(float(x) for x in v),
        "object": np.array(list(v), dtype=object),
        "numpy_scalars": [np.float64(x) for x in v],
    }


def invalid_variants(v):
    return {
        "complex": v.astype(complex),
        "strings": np.array([str(x) for x in v]),
        "object_none": np.array(list(v[:-1]) + [None], dtype=object),
        "object_text": np.array(list(v[:-1]) + ["1.0"], dtype=object),
        "zero_d": np.array(1.0),
        "empty": np.array([]),
        "column": v.reshape(-1, 1),
        "row": v.reshape(1, -1),
        "huge": np.zeros(10**6),
        "nan": np.full(len(v), np.nan),
        "none": None,
        "text": "q",
    }


CASES = [
    (name, positional, vector)
    for name, positional, _ in METHODS
    for vector in positional
    if vector in VECTORS
]


def test_the_sweep_covers_the_methods():
    assert len(METHODS) >= 35, [m[0] for m in METHODS]
    assert len(CASES) >= 55


@pytest.mark.parametrize("name,positional,vector", CASES, ids=[f"{c[0]}-{c[2]}" for c in CASES])
def test_valid_variants_equal_float64(name, positional, vector):
    for label, variant in valid_variants(VECTORS[vector]).items():
        expected = call(name, arguments(positional, (vector, np.asarray(variant, dtype=float))))
        got = call(name, arguments(positional, (vector, variant)))
        assert same(got, expected), f"{name}({vector}={label})"


@pytest.mark.parametrize("name,positional,vector", CASES, ids=[f"{c[0]}-{c[2]}" for c in CASES])
def test_invalid_variants_raise_osc_error_naming_the_argument(name, positional, vector):
    for label, variant in invalid_variants(VECTORS[vector]).items():
        with pytest.raises(osc.OscError) as info:
            call(name, arguments(positional, (vector, variant)))
        assert vector in str(info.value), f"{name}({vector}={label}): {info.value}"


ALIASED = [
    (name, positional)
    for name, positional, has_out in METHODS
    if has_out and np.shape(call(name, arguments(positional))) == (N,)
]


@pytest.mark.parametrize("name,positional", ALIASED, ids=[a[0] for a in ALIASED])
def test_out_aliasing_an_input(name, positional):
    assert ALIASED
    expected = call(name, arguments(positional))
    for vector in [p for p in positional if p in VECTORS]:
        buffer = VECTORS[vector].copy()
        args = arguments(positional, (vector, buffer))
        try:
            got = getattr(MODEL, name)(*args, out=buffer)
        except osc.OscError:
            continue
        assert got is buffer
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12, err_msg=f"{name} out={vector}")

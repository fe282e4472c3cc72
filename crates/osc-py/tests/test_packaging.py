"""The installed package: public names, type stubs in sync with the extension, docstrings,
py.typed, bundled data, and the module layout."""

import ast
import inspect
import pathlib

import numpy as np

import osc
import osc._native as native

PACKAGE_DIR = pathlib.Path(osc.__file__).parent


def stub_tree():
    return ast.parse((PACKAGE_DIR / "_native.pyi").read_text(encoding="utf-8"))


def public(names):
    return {n for n in names if not n.startswith("_")}


def test_stub_and_marker_are_installed():
    assert (PACKAGE_DIR / "_native.pyi").exists()
    assert (PACKAGE_DIR / "py.typed").exists()


def test_stub_lists_every_public_name():
    tree = stub_tree()
    stub_names = {
        node.name for node in tree.body if isinstance(node, (ast.FunctionDef, ast.ClassDef))
    }
    stub_names |= {
        t.id for node in tree.body if isinstance(node, ast.AnnAssign) for t in [node.target]
    }
    runtime = public(dir(native))
    assert public(stub_names) >= runtime, runtime - stub_names
    # type aliases (Array, ArrayLike, Frame, ...) exist only in the stub
    aliases = {n.targets[0].id for n in tree.body if isinstance(n, ast.Assign)}
    assert {n for n in public(stub_names) if n not in runtime} <= aliases


def test_stub_methods_match_classes():
    tree = stub_tree()
    classes = {node.name: node for node in tree.body if isinstance(node, ast.ClassDef)}
    for name in public(dir(native)):
        obj = getattr(native, name)
        if not isinstance(obj, type) or issubclass(obj, BaseException):
            continue
        node = classes[name]
        stub_members = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        for base in node.bases:  # the stub-only mixin of the posture methods
            if isinstance(base, ast.Name) and base.id in classes:
                stub_members |= {n.name for n in classes[base.id].body if isinstance(n, ast.FunctionDef)}
        runtime_members = public(vars(obj))
        assert runtime_members <= stub_members, (name, runtime_members - stub_members)
        assert public(stub_members) <= runtime_members | {"__init__"}, (name, public(stub_members) - runtime_members)


def test_every_public_name_has_a_docstring():
    for name in public(dir(osc)):
        obj = getattr(osc, name)
        if inspect.ismodule(obj) or isinstance(obj, str):
            continue
        assert obj.__doc__ and len(obj.__doc__.strip()) > 10, name
        if isinstance(obj, type):
            for member, value in vars(obj).items():
                if member.startswith("_"):
                    continue
                assert value.__doc__ and value.__doc__.strip(), f"{name}.{member}"


def test_help_is_useful(capsys):
    help(osc.Model)
    text = capsys.readouterr().out
    for word in ["mass_matrix", "jacobian", "task_inertia", "from_urdf", "[v; ω]"]:
        assert word in text


def test_signatures_are_introspectable():
    sig = inspect.signature(osc.Model.jacobian)
    assert list(sig.parameters)[:3] == ["self", "q", "frame"]
    assert sig.parameters["task"].kind is inspect.Parameter.KEYWORD_ONLY
    assert "q" in inspect.signature(osc.DynamicDecoupling.torque).parameters


def test_module_exports():
    assert issubclass(osc.OscError, ValueError)
    assert osc.OscError.__module__ == "osc"
    assert osc.Model.__module__ == "osc"
    assert osc.__version__ == native.__version__
    assert set(osc.__all__) >= public(dir(native))


def test_bundled_urdf_text():
    text = osc.models.urdf("panda")
    assert text.lstrip().startswith("<") and "panda_joint7" in text
    m = osc.Model.from_urdf_string(text)
    np.testing.assert_array_equal(m.mass_matrix(np.zeros(7)), osc.models.panda().mass_matrix(np.zeros(7)))


def test_long_calls_release_the_gil():
    """A long Rust call (an unreachable inverse-kinematics target, ~10⁴ iterations) lets other
    Python threads run meanwhile: it releases the GIL."""
    import threading

    m = osc.models.puma560()
    far = np.eye(4)
    far[:3, 3] = [5.0, 0.0, 0.0]
    started, finished = threading.Event(), threading.Event()

    def worker():
        started.set()
        try:
            m.inverse_kinematics("flange", far, np.zeros(6), max_iterations=20000)
        except osc.OscError:
            pass
        finished.set()

    t = threading.Thread(target=worker)
    t.start()
    started.wait()
    ticks = 0
    while not finished.is_set():
        ticks += 1
    t.join()
    assert ticks > 1000


def test_shared_model_across_threads_raises_not_crashes():
    """A model is not for concurrent use: a second thread gets RuntimeError, never a crash."""
    import threading

    m = osc.models.panda()
    q = np.zeros(7)
    done = threading.Event()

    def worker():
        for _ in range(300):
            m.christoffel_symbols(q)
        done.set()

    t = threading.Thread(target=worker)
    t.start()
    outcomes = set()
    while not done.is_set():
        try:
            m.mass_matrix(q)
            outcomes.add("ok")
        except RuntimeError:
            outcomes.add("busy")
    t.join()
    assert outcomes <= {"ok", "busy"}
    np.testing.assert_allclose(m.mass_matrix(q), osc.models.panda().mass_matrix(q))


def stub_parameters(node):
    """(name, kind) of the parameters of a stub function, without self."""
    a = node.args
    params = [(p.arg, "positional") for p in a.posonlyargs + a.args]
    params += [(p.arg, "keyword") for p in a.kwonlyargs]
    return [p for p in params if p[0] != "self"]


def runtime_parameters(function):
    kinds = {
        inspect.Parameter.POSITIONAL_ONLY: "positional",
        inspect.Parameter.POSITIONAL_OR_KEYWORD: "positional",
        inspect.Parameter.KEYWORD_ONLY: "keyword",
    }
    return [(p.name, kinds[p.kind]) for p in inspect.signature(function).parameters.values() if p.name != "self"]


def test_stub_signatures_match_model_methods():
    """Every method of the Model stub has the runtime's parameter names, in order, with the
    same positional / keyword-only split (catches a renamed method or keyword)."""
    tree = stub_tree()
    model = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Model")
    checked = 0
    for node in model.body:
        if not isinstance(node, ast.FunctionDef) or node.name.startswith("_"):
            continue
        if any(isinstance(d, ast.Name) and d.id == "property" for d in node.decorator_list):
            continue
        assert stub_parameters(node) == runtime_parameters(getattr(osc.Model, node.name)), node.name
        checked += 1
    assert checked > 40

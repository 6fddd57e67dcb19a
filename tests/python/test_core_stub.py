"""python/snnctrl/_core.pyi matches the extension: the same names, the same signatures.

The stub is written by scripts/gen_core_stub.py; this test reads it with ``ast`` and
compares it with what ``snnctrl._core`` exports at run time: every public function and
class in both directions, every class's methods and properties (and ``__init__`` where
the class has a constructor), and each signature's parameter names, defaults and types
as pybind11's docstrings give them.
"""

import ast
import importlib.util
import inspect
import pathlib

import pytest

from snnctrl import _core

ROOT = pathlib.Path(__file__).resolve().parents[2]
STUB_PATH = ROOT / "python" / "snnctrl" / "_core.pyi"
HINT = "run python scripts/gen_core_stub.py"


def _generator():
    spec = importlib.util.spec_from_file_location("gen_core_stub", ROOT / "scripts" / "gen_core_stub.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    return gen


GEN = _generator()
STUB = ast.parse(STUB_PATH.read_text(encoding="utf-8"))


def stub_defs(body):
    """Name -> list of def/class nodes (overloads give several) of one stub body."""
    out = {}
    for node in body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            out.setdefault(node.name, []).append(node)
    return out


def decorators(node):
    return {d.id for d in node.decorator_list if isinstance(d, ast.Name)} - {"overload"}


def stub_signature(node, skip_self):
    """(params, returns) of a stub def, spelled as the stub writes them."""
    args = node.args.args[1:] if skip_self else node.args.args
    defaults = [False] * (len(args) - len(node.args.defaults)) + [True] * len(node.args.defaults)
    params = [(a.arg, ast.unparse(a.annotation), d) for a, d in zip(args, defaults)]
    return params, ast.unparse(node.returns)


def runtime_signatures(doc, name, skip_self):
    """The same, from pybind11's docstring (through the generator's spelling rules)."""
    out = []
    for params, returns, _ in GEN.signatures(doc, name):
        params = params[1:] if skip_self else params
        spelled = GEN.spell(returns)
        out.append(([(p, GEN.spell(a), d) for p, a, d in params], "Any" if spelled == "object" else spelled))
    return out


MODULE = stub_defs(STUB.body)
RUNTIME = GEN.public_names(_core)


def test_module_names_both_ways():
    missing = sorted(set(RUNTIME) - set(MODULE))
    extra = sorted(set(MODULE) - set(RUNTIME))
    assert not missing, f"exported by snnctrl._core, not in _core.pyi: {missing}; {HINT}"
    assert not extra, f"in _core.pyi, not exported by snnctrl._core: {extra}; {HINT}"


@pytest.mark.parametrize("name", [n for n in RUNTIME if inspect.isclass(getattr(_core, n))])
def test_class_members_both_ways(name):
    cls = getattr(_core, name)
    (node,) = MODULE[name]
    assert isinstance(node, ast.ClassDef), f"{name}: a class in the extension, a function in the stub; {HINT}"
    stub_bases = [ast.unparse(b) for b in node.bases]
    assert stub_bases == [b.__name__ for b in cls.__bases__ if b.__module__ == "builtins" and b is not object]
    members = stub_defs(node.body)
    runtime = [] if issubclass(cls, BaseException) else GEN.public_names(cls)
    assert sorted(members) == sorted(runtime), f"{name}: members differ; {HINT}"
    for mname in runtime:
        member = vars(cls)[mname]
        nodes = members[mname]
        if isinstance(member, property):
            assert [decorators(n) for n in nodes] == [{"property"}], f"{name}.{mname}: a property; {HINT}"
            got = [stub_signature(n, skip_self=True)[1] for n in nodes]
            want = [r for _, r in runtime_signatures(member.fget.__doc__, "", skip_self=True)] or ["Any"]
            assert got == want, f"{name}.{mname}: type {got} in the stub, {want} in the extension; {HINT}"
            continue
        static = isinstance(member, staticmethod)
        doc = member.__func__.__doc__ if static else member.__doc__
        assert all(decorators(n) == ({"staticmethod"} if static else set()) for n in nodes), f"{name}.{mname}"
        got = [stub_signature(n, skip_self=not static) for n in nodes]
        want = runtime_signatures(doc, mname, skip_self=not static)
        assert got == want, f"{name}.{mname}: signatures differ; {HINT}"


@pytest.mark.parametrize("name", [n for n in RUNTIME if not inspect.isclass(getattr(_core, n))])
def test_function_signatures(name):
    nodes = MODULE[name]
    assert all(isinstance(n, ast.FunctionDef) for n in nodes), f"{name}: a function in the extension; {HINT}"
    got = [stub_signature(n, skip_self=False) for n in nodes]
    want = runtime_signatures(getattr(_core, name).__doc__, name, skip_self=False)
    assert want, f"{name}: pybind11 gave no signature"
    assert got == want, f"{name}: signatures differ between _core.pyi and the extension; {HINT}"


def test_stub_and_marker_ship_with_the_package():
    import snnctrl

    pkg = pathlib.Path(snnctrl.__file__).parent
    assert (pkg / "_core.pyi").is_file() and (pkg / "py.typed").is_file()

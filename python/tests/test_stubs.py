"""The type stubs (pathsafe.pyi, installed beside the module) describe the module as built:
every public name of the module is in the stubs and every stubbed name exists, down to the
methods and properties of each class, and every public function and class has a docstring."""

import ast
import pathlib

import pytest

import pathsafe

STUBS = pathlib.Path(pathsafe.__file__).with_name("pathsafe.pyi")
ALIASES = {"FloatArray", "ArrayLike", "Obstacles"}  # typing helpers of the stub file itself


def stubbed():
    tree = ast.parse(STUBS.read_text())
    names = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            members = set()
            for item in node.body:
                if isinstance(item, (ast.FunctionDef, ast.AnnAssign, ast.Assign)):
                    target = item.name if isinstance(item, ast.FunctionDef) else (
                        item.target.id if isinstance(item, ast.AnnAssign) else item.targets[0].id)
                    members.add(target)
            names[node.name] = members
        elif isinstance(node, ast.FunctionDef):
            names[node.name] = None
        elif isinstance(node, ast.AnnAssign):
            names[node.target.id] = None
        elif isinstance(node, ast.Assign):
            names[node.targets[0].id] = None
    return names


def test_stubs_are_installed_beside_the_module():
    assert STUBS.is_file()


def test_every_public_name_is_stubbed_and_exists():
    stubs = stubbed()
    public = {n for n in dir(pathsafe) if not n.startswith("_")} | {"__version__"}
    assert public == set(stubs) - ALIASES
    for name, members in stubs.items():
        if members is None or name in ALIASES:
            continue
        cls = getattr(pathsafe, name)
        if issubclass(cls, BaseException):
            continue  # file, field: set on each raised instance
        for member in members - {"__init__"}:
            assert hasattr(cls, member), f"{name}.{member} is stubbed but not in the module"
        own = {m for m in vars(cls) if not m.startswith("_")} - {"name", "value"}
        if issubclass(type(cls), type) and hasattr(cls, "__members__"):
            own -= set(cls.__members__)
        assert own <= members | set(getattr(cls, "__members__", {})), f"{name}: not stubbed {own - members}"


@pytest.mark.parametrize("name", [n for n in dir(pathsafe) if not n.startswith("_") and callable(getattr(pathsafe, n))])
def test_public_callables_have_docstrings(name):
    assert (getattr(pathsafe, name).__doc__ or "").strip(), name

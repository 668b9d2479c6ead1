"""The type stubs against the binding: the ``Literal`` names of ``method`` and ``policy`` are
exactly the names the binding accepts, and every public item has a docstring at run time."""

from __future__ import annotations

import ast
import inspect
import re
from pathlib import Path

import numpy as np
import pytest

import trunk_kinematics as tk

STUB = Path(tk.__file__).with_name("_core.pyi")


def literal_names(alias: str) -> list[str]:
    """The strings of ``alias: TypeAlias = Literal[...]`` in the stub."""
    for node in ast.parse(STUB.read_text(encoding="utf-8")).body:
        if isinstance(node, ast.AnnAssign) and ast.unparse(node.target) == alias:
            assert isinstance(node.value, ast.Subscript)
            assert ast.unparse(node.value.value) == "Literal"
            elements = node.value.slice
            items = elements.elts if isinstance(elements, ast.Tuple) else [elements]
            return [ast.literal_eval(e) for e in items]
    raise AssertionError(f"{alias} not in {STUB}")


def names_in_message(call: object) -> list[str]:
    """The quoted names of the ValueError of an unknown name."""
    with pytest.raises(ValueError) as err:
        call()  # type: ignore[operator]
    listed = str(err.value).split("expected", 1)[1].split(", got", 1)[0]
    return re.findall(r'"([a-z_]+)"', listed)


def test_method_literal_is_what_the_binding_accepts() -> None:
    methods = literal_names("_Method")
    robot = tk.Robot(lengths=[1.0, 1.0, 1.0])
    start = np.zeros((3, 3))
    for method in methods:
        assert robot.solve([0.5, 0.5, 2.0], start, method=method).status == tk.Status.CONVERGED
        robot.solve_trajectory(tk.helix(3.0, 3), start, method=method)
        robot.solve_batch(tk.helix(3.0, 3), start, method=method)
    rejected = names_in_message(lambda: robot.solve([0.5, 0.5, 2.0], start, method="newton"))
    assert rejected == methods


def test_policy_literal_is_what_the_binding_accepts() -> None:
    policies = literal_names("_Policy")
    robot = tk.Robot(lengths=[1.0, 1.0])
    start, target = np.zeros((2, 3)), np.array([[0.0, 0.6, 0.8], [0.0, 0.0, 1.0]])
    for policy in policies:
        robot.correct(start, target, policy=policy)
    assert names_in_message(lambda: robot.correct(start, target, policy="best")) == policies


def test_every_public_item_has_a_docstring() -> None:
    for name in tk.__all__:
        item = getattr(tk, name)
        if name in ("__version__", "STATUS_NAMES"):
            continue
        assert inspect.getdoc(item), name
        if inspect.isclass(item) and not issubclass(item, BaseException):
            for attr, value in vars(item).items():
                if attr.startswith("_") or name == "Status":
                    continue
                assert inspect.getdoc(value), f"{name}.{attr}"


def stub_items() -> list[tuple[str, ast.FunctionDef | ast.ClassDef]]:
    """The public classes, functions, methods and properties of the stub, by qualified name."""
    items: list[tuple[str, ast.FunctionDef | ast.ClassDef]] = []
    for node in ast.parse(STUB.read_text(encoding="utf-8")).body:
        if isinstance(node, ast.FunctionDef | ast.ClassDef) and not node.name.startswith("_"):
            items.append((node.name, node))
        if isinstance(node, ast.ClassDef):
            for item in node.body:
                if isinstance(item, ast.FunctionDef) and not item.name.startswith("_"):
                    items.append((f"{node.name}.{item.name}", item))
    return items


def test_every_public_item_of_the_stub_has_a_docstring() -> None:
    """The API reference (mkdocstrings) is rendered from the stub: an item without a
    docstring there would be missing from the site."""
    items = stub_items()
    assert len(items) > 50
    missing = [name for name, node in items if not ast.get_docstring(node)]
    assert missing == []


def test_the_api_page_covers_the_public_api() -> None:
    page = Path(__file__).parents[1] / "docs" / "python-api.md"
    documented = set(re.findall(r"^::: (\S+)", page.read_text(encoding="utf-8"), re.MULTILINE))
    modules = {"plot": "trunk_kinematics.plot", "animate": "trunk_kinematics.plot"}
    modules |= {"plot_workspace": "trunk_kinematics.plot", "view": "trunk_kinematics.view"}
    for name in tk.__all__:
        path = f"{modules.get(name, 'trunk_kinematics')}.{name}"
        assert path in documented, f"{path} is not on docs/python-api.md"
    assert "trunk_kinematics.view.View" in documented  # what tk.view returns


def stub_docstrings() -> list[tuple[str, object, str | None]]:
    """(qualified name, runtime object, stub docstring) of every public class, function, method
    and property of the stub (dunders only where the stub documents them; not overloads)."""
    found: list[tuple[str, object, str | None]] = []

    def visit(node: ast.stmt, owner: object, prefix: str) -> None:
        if not isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            return
        if any(ast.unparse(d) == "overload" for d in node.decorator_list):
            return
        doc = ast.get_docstring(node)
        dunder = node.name.startswith("__")
        if node.name.startswith("_") and not (dunder and doc):
            return
        runtime = getattr(owner, node.name)
        found.append((prefix + node.name, runtime, doc))
        if isinstance(node, ast.ClassDef):
            for child in node.body:
                visit(child, runtime, f"{prefix}{node.name}.")

    for node in ast.parse(STUB.read_text(encoding="utf-8")).body:
        visit(node, tk._core, "")
    return found


def test_stub_docstrings_are_the_runtime_docstrings() -> None:
    """One source per docstring: ``help()`` at run time (the binding's doc comments) and the
    stub's docstrings (what editors and the docs site show) say the same, word for word."""
    items = stub_docstrings()
    assert len(items) > 60
    differ = [
        name
        for name, runtime, doc in items
        if doc is None or inspect.getdoc(runtime) != inspect.cleandoc(doc)
    ]
    assert not differ, f"{len(differ)} of {len(items)} docstrings differ: {differ}"

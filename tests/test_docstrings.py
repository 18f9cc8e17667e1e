"""Every public callable, class and property of snakecpp._core (and its submodules) says more than its signature:
pybind11 writes the signature lines itself, so a binding without a docstring still has a non-empty __doc__, and
help() shows only argument names and types. Issue 17 (item 5) asks for shapes, units and the paper's equation
numbers there. (A property has no generated text: its docstring is what the binding gave, or None.)

    python3 tests/test_docstrings.py      # lists the undocumented names, and how many of how many
"""
from __future__ import annotations

import inspect
import re
import types
from typing import Any, Iterator

import pytest

# Methods a user calls by name: public ones, and the constructor (its docstring is what help(Class) shows for the
# arguments). Other dunders (__repr__, __eq__, __getstate__, ...) are protocol, not API.
_PUBLIC_DUNDERS = {"__init__", "__call__"}


def _is_public(name: str) -> bool:
    return not name.startswith("_") or name in _PUBLIC_DUNDERS


def _signature_line(name: str, line: str) -> bool:
    """True for a line pybind11 generates: `name(...)` (optionally `-> type`), or `N. name(...)` of an overload."""
    return re.match(rf"^(\d+\. )?{re.escape(name)}\(.*\)( -> .+)?$", line.strip()) is not None


def undocumented_parts(name: str, doc: str | None) -> list[str]:
    """The parts of a pybind11 function docstring that carry no text beyond the generated signature: [] if it is
    documented, ["name"] if the single signature has nothing after it, ["name (overload 2)", ...] for each overload
    without text of its own (each overload is a separate signature, so each needs its own words)."""
    lines = (doc or "").splitlines()
    if len(lines) >= 2 and lines[1].strip() == "Overloaded function.":
        # pybind11's layout: `name(*args, **kwargs)`, `Overloaded function.`, then per overload `N. name(...)` and
        # that overload's text.
        blocks: list[list[str]] = []
        for line in lines[2:]:
            if re.match(rf"^\d+\. {re.escape(name)}\(", line.strip()):
                blocks.append([])
            elif blocks:
                blocks[-1].append(line)
        return [f"{name} (overload {i + 1})" for i, text in enumerate(blocks) if not "".join(text).strip()]
    text = [line for line in lines if line.strip() and not _signature_line(name, line)]
    return [] if text else [name]


def _class_doc_is_empty(cls: type) -> bool:
    doc = cls.__doc__ or ""
    if isinstance(cls, type) and hasattr(cls, "__members__") and "Members:" in doc:
        # A py::enum_ appends its member list to whatever docstring it was given: that list is generated, not text.
        doc = doc.split("Members:")[0]
    return not doc.strip()


def _is_routine(obj: Any) -> bool:
    return inspect.isbuiltin(obj) or inspect.isroutine(obj) or type(obj).__name__ == "instancemethod"


def walk(module: types.ModuleType) -> Iterator[tuple[str, str | None, str]]:
    """(qualified name, docstring, kind) of every public module function, class, method, constructor and property
    under `module`, submodules included; kind is "function", "class" or "property"."""
    seen: set[int] = set()

    def visit_class(qual: str, cls: type) -> Iterator[tuple[str, str | None, str]]:
        yield qual, None, "class"
        # Only what the class itself defines: an inherited pybind11_object.__init__ is not this class's API.
        for attr, raw in vars(cls).items():
            if not _is_public(attr):
                continue
            if isinstance(raw, (staticmethod, classmethod)):
                raw = raw.__func__
            if isinstance(raw, (types.WrapperDescriptorType, types.MethodDescriptorType)):
                # A slot of the type itself (e.g. the __init__ of a class bound without a constructor, which raises
                # "No constructor defined"), not a binding: Python wrote its text.
                continue
            if isinstance(raw, type):
                yield from visit_class(f"{qual}.{attr}", raw)
            elif isinstance(raw, property):
                yield f"{qual}.{attr}", raw.__doc__, "property"
            elif _is_routine(raw) or callable(raw) and not isinstance(raw, cls):
                yield f"{qual}.{attr}", getattr(raw, "__doc__", None), "function"

    def visit_module(qual: str, mod: types.ModuleType) -> Iterator[tuple[str, str | None, str]]:
        if id(mod) in seen:
            return
        seen.add(id(mod))
        for attr, obj in vars(mod).items():
            if not _is_public(attr):
                continue
            if isinstance(obj, types.ModuleType):
                # Submodules of the extension (snakecpp._core.dynamixel, ...), not modules it merely imports.
                if obj.__name__.startswith(module.__name__ + "."):
                    yield from visit_module(f"{qual}.{attr}", obj)
            elif isinstance(obj, type):
                # A class re-exported from another submodule is checked where it is defined.
                if getattr(obj, "__module__", "") == mod.__name__:
                    yield from visit_class(f"{qual}.{attr}", obj)
            elif _is_routine(obj):
                yield f"{qual}.{attr}", obj.__doc__, "function"

    yield from visit_module(module.__name__, module)


def survey(module: types.ModuleType) -> tuple[list[str], int]:
    """(the undocumented names, how many callables, classes and properties were looked at)."""
    missing: list[str] = []
    count = 0
    for qual, doc, kind in walk(module):
        count += 1
        if kind == "class":
            cls = eval_path(module, qual)
            if _class_doc_is_empty(cls):
                missing.append(qual)
        elif kind == "property":
            if not (doc or "").strip():
                missing.append(qual)
        else:
            prefix, _, short = qual.rpartition(".")
            missing += [f"{prefix}.{part}" for part in undocumented_parts(short, doc)]
    return missing, count


def eval_path(module: types.ModuleType, qual: str) -> Any:
    obj: Any = module
    for part in qual.split(".")[len(module.__name__.split(".")):]:
        obj = getattr(obj, part)
    return obj


# --- the checker itself must be able to fail ---------------------------------------------------------------------

def test_the_checker_flags_a_bare_signature() -> None:
    assert undocumented_parts("read", "read(self: Bus, id: int) -> int\n") == ["read"]
    assert undocumented_parts("read", "read(self: Bus, id: int) -> int\n\n\n") == ["read"]
    assert undocumented_parts("__init__", "__init__(self: X, a: float = 1.0) -> None\n") == ["__init__"]
    assert undocumented_parts("read", None) == ["read"]


def test_the_checker_accepts_text_after_the_signature() -> None:
    assert undocumented_parts("read", "read(self: Bus, id: int) -> int\n\nThe present position [rad].\n") == []


def test_the_checker_looks_at_each_overload() -> None:
    doc = ("f(*args, **kwargs)\nOverloaded function.\n\n1. f(self: X, a: int) -> None\n\nFrom a count.\n\n"
           "2. f(self: X, s: str) -> None\n\n")
    assert undocumented_parts("f", doc) == ["f (overload 2)"]


def test_the_checker_finds_an_undocumented_binding() -> None:
    """A module of pybind11-shaped objects: builtins whose __doc__ is only the signature, a class without a
    docstring, an enum with only its generated member list. The walk must reach all of them."""
    mod = types.ModuleType("fake_core")
    sub = types.ModuleType("fake_core.sub")
    mod.sub = sub  # type: ignore[attr-defined]

    class Documented:
        """A documented class."""

        def method(self) -> None:
            pass

        @property
        def documented_field(self) -> int:
            """Its unit [m]."""
            return 0

        @property
        def bare_field(self) -> int:
            return 0

    Documented.method.__doc__ = "method(self: Documented) -> None\n"
    Documented.__module__ = "fake_core.sub"

    class Bare:
        pass

    Bare.__doc__ = None
    Bare.__module__ = "fake_core"

    def packet(x: int) -> bytes:
        return b""

    packet.__doc__ = "packet(x: int) -> bytes\n\nAn instruction packet: header, ID, length, CRC.\n"

    def bare_function(x: int) -> int:
        return x

    bare_function.__doc__ = "bare_function(x: int) -> int\n"
    sub.Documented = Documented  # type: ignore[attr-defined]
    sub.packet = packet  # type: ignore[attr-defined]
    mod.Bare = Bare  # type: ignore[attr-defined]
    mod.bare_function = bare_function  # type: ignore[attr-defined]
    missing, count = survey(mod)
    assert sorted(missing) == ["fake_core.Bare", "fake_core.bare_function", "fake_core.sub.Documented.bare_field",
                               "fake_core.sub.Documented.method"]
    assert count == 7


# --- the real module ---------------------------------------------------------------------------------------------

def test_every_public_binding_has_a_docstring() -> None:
    core = pytest.importorskip("snakecpp._core")
    missing, count = survey(core)
    assert count > 100, f"the walk found only {count} callables and classes: it no longer reaches the API"
    assert not missing, (f"{len(missing)} of {count} public callables/classes/properties of snakecpp._core have no "
                         "docstring beyond pybind11's signature (write one in cpp/bindings/, with shapes, units [..] "
                         "and the paper's equation):\n  " + "\n  ".join(missing))


if __name__ == "__main__":
    import snakecpp._core as _core

    names, total = survey(_core)
    print("\n".join(names))
    print(f"{len(names)} of {total} public callables/classes/properties of snakecpp._core are undocumented")

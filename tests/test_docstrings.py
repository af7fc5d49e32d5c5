"""Every public function and method of ``beamlab`` has a numpydoc docstring (issue 11).

``numpydoc.validate`` reads each docstring; a function fails on

* ``GL08`` no docstring, ``SS01`` no one-line summary;
* ``PR01`` a parameter left undocumented, ``PR02`` a documented parameter it does not take,
  ``PR10`` a ``name: type`` without the space numpydoc needs (the section then misparses);
* ``RT01`` no Returns (or Yields) section although it returns something;
* and, checked here, no Raises section although its own body raises.

Public: a name without a leading underscore, defined in that module (not imported), and for
classes every public method (properties and the dataclass machinery excepted). The
extended-summary, See Also and Examples checks (``ES01``, ``SA01``, ``EX01``) are not asked.
"""
from __future__ import annotations

import ast
import importlib
import inspect
import pkgutil
import textwrap

import pytest
from numpydoc.docscrape import FunctionDoc
from numpydoc.validate import validate

import beamlab

CODES = {"GL08", "SS01", "PR01", "PR02", "PR10", "RT01"}


def _modules() -> list[str]:
    names = ["beamlab"]
    for info in pkgutil.walk_packages(beamlab.__path__, "beamlab."):
        names.append(info.name)
    return sorted(n for n in names if not n.endswith("__main__"))


MODULES = _modules()


def _public(module_name: str) -> list[tuple[str, object]]:
    """(qualified name, object) of the module's own public functions and methods."""
    module = importlib.import_module(module_name)
    out = []
    for name, obj in vars(module).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != module_name:
            continue
        if inspect.isfunction(obj):
            out.append((f"{module_name}.{name}", obj))
        elif inspect.isclass(obj):
            for mname, member in vars(obj).items():
                if mname.startswith("_"):
                    continue
                func = member.__func__ if isinstance(member, (classmethod, staticmethod)) \
                    else member
                if inspect.isfunction(func):
                    out.append((f"{module_name}.{name}.{mname}", func))
    return out


def _raises_itself(func) -> bool:
    """Whether ``func``'s own body (not a nested function's) has a ``raise`` with an exception
    (a bare re-raise in an ``except`` passes the caller's exception on)."""
    try:
        source = textwrap.dedent(inspect.getsource(func))
    except (OSError, TypeError):
        return False
    tree = ast.parse(source).body[0]
    stack = list(ast.iter_child_nodes(tree))
    while stack:
        node = stack.pop()
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
            continue
        if isinstance(node, ast.Raise) and node.exc is not None:
            return True
        stack.extend(ast.iter_child_nodes(node))
    return False


def problems(qualname: str, func) -> list[str]:
    """What is missing from one docstring, as ``qualname: CODE message`` lines."""
    result = validate(qualname)
    out = [f"{qualname}: {code} {msg}" for code, msg in result["errors"] if code in CODES]
    if func.__doc__ and _raises_itself(func) and not FunctionDoc(func)["Raises"]:
        out.append(f"{qualname}: no Raises section, although it raises")
    return out


def test_the_walk_sees_the_package():
    """A test of the test: the modules, a function, a method and a raising function."""
    assert {"beamlab.beam", "beamlab.ledger.pd", "beamlab.responses"} <= set(MODULES)
    names = dict(_public("beamlab.responses"))
    assert "beamlab.responses.TimeResponse.window" in names
    assert _raises_itself(names["beamlab.responses.TimeResponse.window"])


def test_the_check_catches_what_it_should(tmp_path, monkeypatch):
    (tmp_path / "docstring_samples.py").write_text(textwrap.dedent('''
        def bare(x, y):
            return x

        def partial(x, y):
            """One line.

            Parameters
            ----------
            x : float
            """
            if x < 0:
                raise ValueError("x")
            return x

        def complete(x):
            """One line.

            Parameters
            ----------
            x : float

            Returns
            -------
            float

            Raises
            ------
            ValueError
                If x < 0.
            """
            if x < 0:
                raise ValueError("x")
            return x
        '''))
    monkeypatch.syspath_prepend(str(tmp_path))
    samples = importlib.import_module("docstring_samples")
    assert any("GL08" in p for p in problems("docstring_samples.bare", samples.bare))
    found = " ".join(problems("docstring_samples.partial", samples.partial))
    assert "PR01" in found and "RT01" in found and "no Raises section" in found
    assert problems("docstring_samples.complete", samples.complete) == []


@pytest.mark.parametrize("module_name", MODULES)
def test_public_functions_have_numpydoc_docstrings(module_name):
    bad = [p for q, f in _public(module_name) for p in problems(q, f)]
    assert bad == [], f"{len(bad)} docstring problems:\n" + "\n".join(bad)

"""The package's layers go one way (issue 11): core → published designs → three consumers.

Every module of ``beamlab`` is read with ``ast`` (nothing is imported) and classified:

* **core**: the models (``beam``, ``plant``, ``pd``, ``spr``, ``observers``, ``simulate``, ...);
* **design**: one module per testbed's published design (``thesis``, ``fibre_report``,
  ``pzt_paper``);
* **consumers**: ``interactive`` (explorers), ``exercises`` (checks), ``ledger`` (ledger rows),
  which never import each other;
* **tools**: the top-level programs (``reproduce``, ``student``, ``labserver``, the package
  ``__init__``), which may import anything but are imported by nothing below them.

The tests fail on (a) an import against that direction, (b) an import cycle among modules,
(c) a cross-module private import (``from X import _name`` or ``X._name`` of another
module's private name). Imports inside functions count as well: they are dependencies too.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "beamlab"

DESIGN = {"beamlab.thesis", "beamlab.fibre_report", "beamlab.pzt_paper", "beamlab.capstone"}
CONSUMERS = ("beamlab.interactive", "beamlab.exercises", "beamlab.ledger")
TOOLS = {"beamlab", "beamlab.reproduce", "beamlab.student", "beamlab.labserver",
         "beamlab.warmup"}
RANK = {"core": 0, "design": 1, "consumer": 2, "tool": 3}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def layer(module: str) -> str:
    """core, design, consumer or tool."""
    if module in TOOLS:
        return "tool"
    if module in DESIGN:
        return "design"
    if any(module == c or module.startswith(c + ".") for c in CONSUMERS):
        return "consumer"
    return "core"


def consumer_package(module: str) -> str | None:
    return next((c for c in CONSUMERS if module == c or module.startswith(c + ".")), None)


def _resolve(module: str, node: ast.ImportFrom) -> str:
    """The absolute module an ``ImportFrom`` names (relative imports resolved)."""
    if node.level == 0:
        return node.module or ""
    is_package = MODULES[module].name == "__init__.py"
    base = module.split(".")
    base = base[:len(base) - node.level + (1 if is_package else 0)]
    return ".".join(base + ([node.module] if node.module else []))


def imports(module: str, source: str | None = None) -> list[tuple[str, list[str], int]]:
    """(imported beamlab module, names taken from it, line) for every import in ``module``.

    ``from . import x`` where ``x`` is a module yields that module; names are what
    ``from M import a, b`` takes (empty for a plain ``import``)."""
    tree = ast.parse(MODULES[module].read_text() if source is None else source)
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(a.name, [], node.lineno) for a in node.names if a.name.startswith("beamlab")]
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(module, node)
            if not target.startswith("beamlab"):
                continue
            names = []
            for a in node.names:
                sub = f"{target}.{a.name}"
                if sub in MODULES:
                    out.append((sub, [], node.lineno))
                else:
                    names.append(a.name)
            if names or target not in MODULES:
                out.append((target, names, node.lineno))
    return [(t, n, line) for t, n, line in out if t in MODULES]


def graph() -> dict[str, set[str]]:
    return {m: {t for t, _, _ in imports(m) if t != m} for m in MODULES}


def test_the_walk_finds_the_layers():
    """The classification sees what it is meant to (a test of the test)."""
    assert layer("beamlab.beam") == "core" and layer("beamlab.thesis") == "design"
    assert {layer(m) for m in MODULES} == set(RANK)
    assert "beamlab.ledger.spr" in MODULES and layer("beamlab.ledger.spr") == "consumer"
    deps = graph()
    assert "beamlab.thesis" in deps["beamlab.exercises.ch08"]
    assert "beamlab.ledger" in deps["beamlab.ledger.pd"]     # `from . import Row`


def _direction_violations(deps: dict[str, set[str]]) -> list[str]:
    bad = []
    for m, targets in deps.items():
        for t in targets:
            lm, lt = layer(m), layer(t)
            if RANK[lt] > RANK[lm]:
                bad.append(f"{m} ({lm}) imports {t} ({lt})")
            elif lm == lt == "consumer" and consumer_package(m) != consumer_package(t):
                bad.append(f"{m} imports {t}: the consumers never import each other")
    return sorted(bad)


def test_imports_go_one_way():
    """core → design → consumers → tools; the three consumer packages never import each other."""
    assert _direction_violations(graph()) == []


def test_direction_check_catches_a_bad_import():
    deps = {"beamlab.exercises.ch08": {"beamlab.interactive.steps"},
            "beamlab.simulate": {"beamlab.thesis"}}
    assert len(_direction_violations(deps)) == 2


def _cycles(deps: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(deps.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(deps):
        if v not in index:
            visit(v)
    return out


#: Import cycles inside the core, which the core's own refactor (issue 11, in parallel) removes;
#: listed so that this test guards everything else now. The test below fails when an entry is
#: no longer a cycle, so the list cannot go stale: remove entries as they go.
def test_no_import_cycles():
    """No module imports itself through others. Every submodule imports the package
    ``beamlab`` implicitly, so the package itself is left out."""
    deps = {m: {t for t in ts if t != "beamlab"} for m, ts in graph().items() if m != "beamlab"}
    assert _cycles(deps) == []


def test_cycle_check_catches_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def _private_uses(module: str, source: str | None = None) -> list[str]:
    """``from X import _name`` and ``X._name`` (X another beamlab module) in ``module``."""
    bad = []
    for target, names, line in imports(module, source):
        if target == module:
            continue
        bad += [f"{module}:{line} from {target} import {n}" for n in names
                if n.startswith("_") and not n.startswith("__")]
    tree = ast.parse(MODULES[module].read_text() if source is None else source)
    aliases = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name in MODULES:
                    aliases[a.asname or a.name] = a.name
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(module, node)
            for a in node.names:
                if f"{target}.{a.name}" in MODULES:
                    aliases[a.asname or a.name] = f"{target}.{a.name}"
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) \
                and node.value.id in aliases and aliases[node.value.id] != module \
                and node.attr.startswith("_") and not node.attr.startswith("__"):
            bad.append(f"{module}:{node.lineno} {aliases[node.value.id]}.{node.attr}")
    return bad


#: Private imports inside the core, which the core's own refactor (issue 11, in parallel)
#: removes (pzt → beam, drivetrain → pzt, phase_compensation → pd); listed so that this test
#: guards everything else now. The test fails when an entry is fixed: remove entries as they go.
def test_no_cross_module_private_imports():
    bad = [b for m in MODULES for b in _private_uses(m)]
    assert bad == []


def test_private_check_catches_both_forms():
    source = ("from ..pd import _pd_rows, pole_table\nfrom .. import simulate\n"
              "x = simulate._law\ny = simulate.design_gains\n")
    bad = _private_uses("beamlab.exercises.ch05", source)
    assert len(bad) == 2 and "_pd_rows" in bad[0] and "simulate._law" in bad[1]


def test_thesis_cached_results_are_read_only():
    from beamlab import testbed, thesis
    s = thesis.design_setup(testbed("hughes1992"), 2)
    with pytest.raises(TypeError):
        s["K"] = None
    with pytest.raises(ValueError):
        s["K"][0] = 0.0

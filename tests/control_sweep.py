"""Driving every control of a live figure through its whole range, for the chapter tests
(issue 12: "a unit test drives every control of every explorer through its minimum, its maximum
and a seeded random sample of values and combinations")."""
from __future__ import annotations

import numpy as np


def control_values(spec, rng, n_random):
    """A control's minimum, maximum and seeded random values (log-uniform on a log slider)."""
    kind = spec["kind"]
    if kind in ("slider", "logslider"):
        lo, hi = spec["min"], spec["max"]
        if kind == "logslider":
            draws = 10 ** rng.uniform(np.log10(lo), np.log10(hi), n_random)
        else:
            draws = rng.uniform(lo, hi, n_random)
        return [lo, hi, *draws.tolist()]
    if kind in ("toggle", "dropdown"):
        options = [v for _, v in spec["options"]]
        return options + [options[i] for i in rng.integers(0, len(options), n_random)]
    if kind == "checkbox":
        return [False, True]
    return [1, 2]                                   # a button: two clicks


def undrawable(widget) -> list:
    """Series with a NaN that is not a break of a line (NaN in one coordinate only), or a
    value a log axis cannot draw (≤ 0)."""
    panels = widget.figure["panels"]
    bad = []
    for key, s in widget.series.items():
        axes = panels[s.get("panel", 0)]
        coords = {name: s[name] for name in ("x", "y", "x2", "y2") if isinstance(s.get(name), list)}
        lengths = {len(v) for v in coords.values()}
        if len(coords) > 1 and len(lengths) == 1:
            gaps = {name: tuple(i for i, v in enumerate(vals) if v is None)
                    for name, vals in coords.items()}
            if len(set(gaps.values())) > 1:
                bad.append(f"{key}: NaN in one coordinate only")
        elif any(v is None for vals in coords.values() for v in vals):
            bad.append(f"{key}: NaN")
        for name, vals in coords.items():
            scale = axes[name[0]].get("scale", "linear")
            if scale == "log" and any(v is not None and v <= 0 for v in vals):
                bad.append(f"{key}: {name} ≤ 0 on a log axis")
    return bad


def drive_every_control(widget, *, n_random=20, seed=0):
    """Every control through its minimum, maximum and seeded random values, then random
    combinations of all controls: no exception, and nothing undrawable without a status."""
    rng = np.random.default_rng(seed)
    seen = []
    specs = [c for c in widget.controls]
    for spec in specs:
        for value in control_values(spec, rng, n_random):
            widget.set_value(spec["name"], value)
            assert widget.last_error is None, (spec["name"], value, widget.last_error)
            bad = undrawable(widget)
            assert not bad or widget.status, (spec["name"], value, bad)
            seen.append(widget.status)
    for _ in range(n_random):
        changes = {}
        for spec in specs:
            if spec["kind"] == "button":
                continue
            values = control_values(spec, rng, 1)
            changes[spec["name"]] = values[-1]
        widget.set_values(**changes)
        assert widget.last_error is None, (changes, widget.last_error)
        bad = undrawable(widget)
        assert not bad or widget.status, (changes, bad)
        seen.append(widget.status)
    return seen



def sweep_settings(controls, *, n_random=20, seed=0) -> list[dict]:
    """Settings that sweep a figure's controls: each slider at its minimum and maximum and each
    option of a menu alone, then ``n_random`` seeded random combinations of all of them
    (log-uniform on a log slider, whole numbers on a plain slider, whose steps are whole
    here); buttons and check boxes are left out.

    Parameters
    ----------
    controls : list of dict
        ``LiveFigure.controls``.
    n_random : int
        Random combinations.
    seed : int
        For ``numpy.random.default_rng``.

    Returns
    -------
    list of dict
        Control name → value, for ``LiveFigure.set_values(**setting)``.
    """
    rng = np.random.default_rng(seed)
    specs = [c for c in controls if c["kind"] in ("slider", "logslider", "toggle", "dropdown")]
    settings = []
    for spec in specs:
        if spec["kind"] in ("slider", "logslider"):
            settings += [{spec["name"]: spec["min"]}, {spec["name"]: spec["max"]}]
        else:
            settings += [{spec["name"]: v} for _, v in spec["options"]]
    for _ in range(n_random):
        draw = {}
        for spec in specs:
            if spec["kind"] == "logslider":
                draw[spec["name"]] = float(10 ** rng.uniform(np.log10(spec["min"]),
                                                             np.log10(spec["max"])))
            elif spec["kind"] == "slider":
                draw[spec["name"]] = float(rng.integers(spec["min"], spec["max"] + 1))
            else:
                opts = [v for _, v in spec["options"]]
                draw[spec["name"]] = opts[rng.integers(len(opts))]
        settings.append(draw)
    return settings

"""Chapter 10's narrative (issue 10): a number that results from a computation is printed by a
cell (or formatted into Markdown by one), never typed into a Markdown cell; and no exercise's
answer is shown, to the precision its question asks, in any Markdown or output above its check.

Every value below is computed here from the parameters, not copied from the notebook: the test
fails if the computed quantities the narrative used to type reappear in a Markdown cell, if a
cell stops printing them, or if a change puts an exercise's answer above its check.
"""
from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

import beamlab
from beamlab import published, pzt, pzt_paper
from beamlab.pzt_paper import DISTURBANCE_N

NOTEBOOK = Path(__file__).resolve().parent.parent / "notebooks" / "10_pzt_lqr_drivetrain.ipynb"
P = beamlab.testbed("rpi_pzt1994")
O = P.other
#: a number, and the word right after it (its unit, if it has one)
NUMBER = re.compile(r"(?<![\w.])([-+−]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?)[ \u00a0]?([^\s\d]*)")


def _source(cell) -> str:
    return "".join(cell["source"])


def _outputs(cell) -> str:
    """Everything a code cell shows: streams, and displayed Markdown or plain text."""
    parts = []
    for out in cell.get("outputs", []):
        if "text" in out:
            parts.append("".join(out["text"]))
        data = out.get("data", {})
        for mime in ("text/markdown", "text/plain"):
            if mime in data:
                parts.append("".join(data[mime]))
    return "\n".join(parts)


def _token(number: str) -> re.Pattern:
    """``number`` as a whole number token (not a part of 12.349 or 2.3491)."""
    return re.compile(r"(?<![\d.])" + re.escape(number) + r"(?![\d])")


def _first_interior_max_cm(curve, x) -> float:
    i = np.nonzero((curve[1:-1] > curve[:-2]) & (curve[1:-1] >= curve[2:]))[0][0] + 1
    return float(100 * x[i])


def typed_values():
    """(what, Markdown form the narrative typed, output form a cell must print), all computed."""
    hub = O["clamp_inertia"].value + O["spindle_inertia"].value
    R = O["hub_radius"].value
    i_beam = P.mass_per_length * ((R + P.length) ** 3 - R**3) / 3
    clamped = pzt.clamped_free_modes(P, 4).freq_hz[1:]
    t1 = published.load("rpi_pzt1994_table1")
    dx, dr, scale_mm, opt_cm = 0.0, 0.0, {}, {}
    for label, n in (("1-3", 3), ("1-4", 4)):
        res = pzt.placement(P, n)
        rows = [r for r in t1.rows if r["entry"].startswith(label + "/")]
        s0 = float(rows[0]["strain_max_microstrain"])
        for j, r in enumerate(rows):
            dx = max(dx, abs(100 * res.x_m[j] - float(r["x_cm"])))
            dr = max(dr, abs(res.ratio[j] * s0 / float(r["strain_max_microstrain"]) - 1))
        scale_mm[n] = 1e3 * s0 * 1e-6 / abs(res.strain[0])
        opt_cm[n] = 100 * res.x_m[1:]
    ei = P.youngs_modulus * P.depth * P.thickness**3 / 12
    static_mm = 1e3 * DISTURBANCE_N * P.length**3 / (3 * ei)
    x = np.linspace(0.0, P.length, 20001)
    unsigned3 = _first_interior_max_cm(
        np.abs(pzt.clamped_free_modes(P, 3).shape(x, derivative=2)[1:]).sum(axis=0), x)
    lit = {r.key: r.freq_hz for r in pzt.table_b_readings(P)}[pzt_paper.TABLE_B_READING]
    rows = [
        ("hub inertia, clamp + spindle (kg m²)", f"{hub:.3f} kg m", f"{hub:.3f}"),
        ("hub over the beam's moment about the spindle", f"{hub / i_beam:.0f} times",
         f"{hub / i_beam:.1f}"),
        ("the beam's moment about the spindle (kg m²)", f"{i_beam:.4f} kg m", f"{i_beam:.4f}"),
        ("largest site deviation from Table 1 (cm)", f"{dx:.2f} cm", f"{dx:.3f}"),
        ("largest strain-ratio deviation from Table 1 (%)", f"{100 * dr:.1f} %",
         f"{100 * dr:.3f}"),
        ("tip deflection per mode of Table 1's microstrains, modes 1-3 (mm)",
         f"{scale_mm[3]:.1f} mm", f"{scale_mm[3]:.1f}"),
        ("the same, modes 1-4 (mm)", f"{scale_mm[4]:.1f} mm", f"{scale_mm[4]:.1f}"),
        ("static cantilever deflection under the disturbance (mm)", f"{static_mm:.0f} mm",
         f"{static_mm:.2f}"),
        ("the beam's first clamped-free frequency (Hz)", f"{clamped[0]:.1f} Hz",
         f"{clamped[0]:.3f}"),
        ("maximum of the unsigned sum of |psi''|, modes 1-3 (cm)", f"{unsigned3:.1f} cm",
         f"{unsigned3:.1f}"),
        ("Table B read literally, mode 1 (Hz)", f"{lit[0]:.1f} Hz", f"{lit[0]:.2f}"),
        ("rotor-on-spring frequency, direct drive (Hz)",
         f"{pzt_paper.rotor_spring_hz(P):.0f} Hz", f"{pzt_paper.rotor_spring_hz(P):.1f}"),
        ("break-away gear ratio", f"{pzt_paper.breakaway_gear_ratio(P):.2f}",
         f"{pzt_paper.breakaway_gear_ratio(P):.3f}"),
    ]
    # The computed optimal sites, rounded as the narrative typed them; Table 1's printed
    # 27.57, 67.50 and 75.48 cm may be quoted as what the paper prints.
    for n, sites in opt_cm.items():
        rows += [(f"optimal site, modes 1-{n} (cm)", f"{s:.1f} cm", f"{s:.2f}") for s in sites]
    return rows


#: Phrases in which the narrative typed a computed bound or a rounded result, whatever digits.
TYPED_PHRASES = [
    r"within [\d.]+ ?% of the exact",                 # the Ritz deviation (§10.1)
    r"within [\d.]+ cm of the SI column",             # Table 1's sites (§10.3)
    r"within [\d.]+ ?% of the printed",               # Table 1's ratios
    r"[\d.]+ mm of tip deflection per mode",          # Table 1's microstrain scale
    r"\(a [\d.]+ mm static cantilever",               # the disturbance (§10.4)
    r"the beam's [\d.]+ Hz",                          # Exercise 10.4's question
    r"a few per ?cent",                               # the direct drive's torque shortfall
]


@pytest.fixture(scope="module")
def cells():
    return json.loads(NOTEBOOK.read_text(encoding="utf-8"))["cells"]


def typed_in_markdown(cells) -> list[str]:
    """The computed values and phrases that a Markdown cell (or a Markdown f-string literal in
    a code cell) types; empty when the narrative computes them."""
    found, values = [], typed_values()
    for i, cell in enumerate(cells):
        text = _source(cell)
        for what, typed, _ in values:
            if _token(typed).search(text):
                found.append(f"cell {i} ({cell.get('id')}) types {typed!r}: {what}")
        if cell["cell_type"] == "markdown":
            found += [f"cell {i} ({cell.get('id')}) types {m.group()!r}"
                      for phrase in TYPED_PHRASES for m in re.finditer(phrase, text)]
    return found


def test_no_computed_number_is_typed_into_the_narrative(cells):
    assert typed_in_markdown(cells) == []


def test_the_computed_numbers_are_printed_by_cells(cells):
    shown = "\n".join(_outputs(c) for c in cells if c["cell_type"] == "code")
    missing = [f"{what}: {printed}" for what, _, printed in typed_values()
               if not _token(printed).search(shown)]
    assert missing == []


def test_the_narratives_claims_hold():
    """What the prose now says without numbers: the hub is many times the beam about the
    spindle, and the coupled model of eq. 21 lies above the exact hub frequencies for every
    mode (a Ritz bound), within a per cent."""
    R = O["hub_radius"].value
    i_beam = P.mass_per_length * ((R + P.length) ** 3 - R**3) / 3
    assert P.hub_inertia / i_beam > 10
    coupled = pzt_paper.model(P, 4).frequencies_hz()[1:]
    exact = beamlab.modes(P, 4).freq_hz[1:]
    assert np.all(coupled > exact) and np.all(coupled / exact - 1 < 0.01)


def exercise_answers():
    """(check called in the notebook, answer, tolerance in the answer's unit, {unit: factor}
    a giveaway could be printed in; "" is a bare number, None any), each computed here."""
    x = np.linspace(0.0, P.length, 20001)
    site_cm = _first_interior_max_cm(np.abs(pzt.superposed_strain(P, 5, x)), x)
    f1 = published.load("rpi_pzt1994_tableB").value("mode", 1, "f_hz")
    t_m = 2 * np.pi * f1 / (O["clamped_free_roots"].value[0] ** 2
                            * np.sqrt(P.youngs_modulus / P.density))
    n_ba = ((O["static_friction"].value + O["added_friction"].value)
            / (P.amp_motor_gain_nm_per_v * O["command_voltage_max"].value))
    R = O["hub_radius"].value
    i_tot = P.hub_inertia + P.mass_per_length * ((R + P.length) ** 3 - R**3) / 3
    f_t = np.sqrt(1.0 / O["compliance"].value / i_tot) / (2 * np.pi)
    return [("ch10.check_five_mode_site(", site_cm, 0.05,
             {"": 1.0, "cm": 1.0, "m": 0.01, "mm": 10.0}),
            ("ch10.check_table_b_slip(", t_m, 2e-3 * t_m,
             {"": 1.0, "m": 1.0, "mm": 1e3, "cm": 1e2}),
            ("ch10.check_breakaway_gear_ratio(", n_ba, 2e-3 * n_ba, {None: 1.0}),
            ("ch10.check_torsional_frequency(", f_t, 2e-3 * f_t,
             {"": 1.0, "Hz": 1.0, "rad/s": 2 * np.pi})]


def answers_shown_above_their_checks(cells) -> list[str]:
    """Numbers above an exercise's check that give its answer to the precision it asks: a
    bare number, or one followed by a unit the answer could be given in (a number with
    another unit, e.g. 8.48 µε against 8.49 Hz, is another quantity)."""
    found = []
    for call, answer, tol, units in exercise_answers():
        at = next(i for i, c in enumerate(cells)
                  if c["cell_type"] == "code" and call in _source(c))
        for i, cell in enumerate(cells[:at]):
            text = _source(cell) if cell["cell_type"] == "markdown" else _outputs(cell)
            for token, unit in NUMBER.findall(text):
                unit = unit.rstrip(".,;:)]'\"")
                k = units.get(None, units.get(unit))
                if k is not None and abs(float(token.replace("−", "-")) - k * answer) <= k * tol:
                    found.append(f"{call[5:-1]}: {token} {unit} in cell {i} ({cell.get('id')})")
    return found


def test_no_exercise_answer_appears_above_its_check(cells):
    assert answers_shown_above_their_checks(cells) == []


def test_the_exercises_ask_the_precision_their_checks_accept(cells):
    """Each question states the precision its check accepts (1 decimal place, 3 significant
    figures), and the check's Expected says the same; the parts answered in words are their
    own cells, each followed by its hint and a model answer."""
    from beamlab.exercises import ch10
    text = {c.get("id"): _source(c) for c in cells if c["cell_type"] == "markdown"}
    questions = [t for t in text.values() if t.lstrip().startswith("**Exercise 10.")
                 or "**Exercise 10.1" in t]
    numeric = [q for q in questions if "compare.**" not in q]
    assert len(numeric) == 4
    assert "to 1 decimal place" in next(q for q in numeric if "Exercise 10.1" in q)
    assert ch10.check_five_mode_site.expected().decimals == 1
    for n, check in ((2, ch10.check_table_b_slip), (3, ch10.check_breakaway_gear_ratio),
                     (4, ch10.check_torsional_frequency)):
        assert "to 3 significant" in next(q for q in numeric if f"Exercise 10.{n}" in q)
        assert check.expected().sig_figs == 3
    ids = [c.get("id") for c in cells]
    for n in (2, 4):
        i = next(j for j, c in enumerate(cells) if c["cell_type"] == "markdown"
                 and _source(c).lstrip().startswith(f"**Exercise 10.{n}, compare.**"))
        assert f'ch10.hint("Exercise 10.{n}")' in _source(cells[i + 1]), ids[i]
        assert "solution" in cells[i + 2].get("metadata", {}).get("tags", []), ids[i]
        assert cells[i + 2]["cell_type"] == "markdown"


def test_exercise_10_4_says_where_its_symbols_are(cells):
    q = next(_source(c) for c in cells if c["cell_type"] == "markdown"
             and _source(c).lstrip().startswith("**Exercise 10.4 "))
    for where in ("p.mass_per_length", "p.hub_inertia", 'other["hub_radius"]', "Table A",
                  "Table C", r"\mu = \rho A"):
        assert where in q, where

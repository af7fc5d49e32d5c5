"""Chapters 5 and 8: the numbers of the narrative are computed, not typed (issue 10).

Two rules of the developers' guide, checked on the committed (executed) notebooks:

* a number the workbook computes is printed by a cell or formatted into a Markdown display by
  code, never typed into a Markdown cell: the values the narrative used to type are computed
  here, and none may appear in a Markdown cell to the digits it was typed with, while each
  appears in some cell's output (or, where the sentence was dropped, nowhere in Markdown);
* an exercise's answer is never shown above its check: every number in the Markdown and the
  outputs above a check is fed to the check itself, and none may be accepted (apart from the
  listed coincidences: counts, section numbers, a sample rate).
"""
from __future__ import annotations

import re
from pathlib import Path

import nbformat
import numpy as np
import pytest

import beamlab
from beamlab.exercises import ch05, ch08
from beamlab.interactive.pd import design_locus
from beamlab.pd import pd_closed_loop, pole_table, rigid_body_design, rigid_body_plant
from beamlab.responses import steady_state
from beamlab.simulate import simulate_continuous_step
from beamlab.thesis import (FRICTION_NM, friction_dead_band_deg, step_gains, step_run,
                            table4_1_gains)
from beamlab.thesis import step_observer as observer_for

NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"
CH05, CH08 = "05_hub_pd_root_locus.ipynb", "08_step_responses.ipynb"
P = beamlab.testbed("hughes1992")

#: A number as printed: optional sign, digits, optional decimals and exponent.
NUMBER = re.compile(r"(?<![\w.])[-+−]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?(?![\w])")
#: References are not quantities: "eq. 4.23", "eqs 4.46–4.50", "Table 4.2", "Fig. 5.3",
#: "§5.4", an equation tag "(4.23)".
REFERENCE = re.compile(r"(?:\b(?:eqs?\.?|Eqs?\.?|Tables?|Figs?\.|Sec\.)|§§?)\s*\d+(?:\.\d+)*"
                       r"(?:\s*(?:[–,-]|and)\s*\d+(?:\.\d+)*)*|\(\d+\.\d+\)")


def numbers(text: str) -> set[str]:
    """The numbers in ``text`` as printed (references removed), without a leading sign."""
    return {t.lstrip("+-−") for t in NUMBER.findall(REFERENCE.sub(" ", text))}


def outputs_text(cell) -> str:
    out = []
    for o in cell.get("outputs", []):
        if o.output_type == "stream":
            out.append(o.text)
        elif "data" in o:
            out.append(o["data"].get("text/markdown", "") + "\n" + o["data"].get("text/plain", ""))
    return "\n".join(out)


@pytest.fixture(scope="module")
def notebooks():
    return {name: nbformat.read(NOTEBOOKS / name, as_version=4) for name in (CH05, CH08)}


def markdown_numbers(nb) -> set[str]:
    return set().union(*(numbers(c.source) for c in nb.cells if c.cell_type == "markdown"))


def output_numbers(nb) -> set[str]:
    return set().union(*(numbers(outputs_text(c)) for c in nb.cells if c.cell_type == "code"))


# --- the values the narrative used to type -------------------------------------------------

@pytest.fixture(scope="module")
def typed_ch05():
    """(what, as it was typed, as a cell prints it) for chapter 5; None: the sentence went."""
    sys = beamlab.plant(P, 5, units="ad", normalisation="hub_angle")
    rigid = rigid_body_plant(sys)
    p, d = table4_1_gains()
    design = rigid_body_design(rigid, p, d)
    poles = {mp.mode: mp for mp in pole_table(pd_closed_loop(sys, p, d), 5)}
    zeta_ol2 = P.measured_damping_ratio[1]
    locus, _ = design_locus(P)          # as §5.3: where fewer pairs than modes are complex
    cplx = np.abs(locus.poles.imag) > 1e-9 * np.abs(locus.poles).max(axis=1, keepdims=True)
    onset = locus.omega_r_rad_s[np.nonzero(cplx.sum(axis=1) // 2 < 5)[0][0]]
    return [
        ("the design's omega_r in Hz", f"{design.omega_r_hz:.2f}", f"{design.omega_r_hz:.2f}"),
        ("the design's omega_r in rad/s", f"{design.omega_r_rad_s:.2f}",
         f"{design.omega_r_rad_s:.2f}"),
        ("the slowest real pole's tau", f"{poles['0'].time_constant_s:.3f}",
         f"{poles['0'].time_constant_s:.3f}"),
        ("the slowest real pole", f"{1 / poles['0'].time_constant_s:.2f}", None),
        ("mode 1's damping ratio at the design", f"{poles['1'].damping_ratio:.1f}",
         f"{poles['1'].damping_ratio:.3f}"),
        ("mode 2's damping gain at the design", f"{poles['2'].damping_ratio / zeta_ol2:.1f}",
         f"{poles['2'].damping_ratio / zeta_ol2:.2f}"),
        ("where mode 1 reaches the real axis, Hz", f"{onset / (2 * np.pi):.2f}",
         f"{onset:.3f}"),
    ]


@pytest.fixture(scope="module")
def typed_ch08():
    cont = simulate_continuous_step(P, n_true=5, design_modes=3, gains=step_gains(P, "pd"),
                                    sample_rate_hz=500.0)
    peak = np.max(np.abs(cont.gauge0_ad))
    f2, f4 = P.measured_freq_hz[1], P.measured_freq_hz[3]
    lqe_hz = np.max(np.abs(np.asarray(observer_for(P, "lqe").poles))) / (2 * np.pi)
    ideal_band = friction_dead_band_deg(P, FRICTION_NM, observer=None, controller="pd")
    reduced = step_run(P, "reduced", quantise=False, friction=True, n_true=5, controller="pd")
    error_deg = 45 - steady_state(reduced, "hub_angle_deg")
    return [
        ("the continuous gauge #0 peak", f"{round(peak, -2):.0f}", f"{peak:.0f}"),
        ("500 Hz over mode 2", f"{500 / f2:.0f}", f"{500 / f2:.0f}"),
        ("500 Hz over mode 4", f"{500 / f4:.0f}", f"{500 / f4:.0f}"),
        ("the LQE's fastest observer pair, Hz", f"{lqe_hz:.0f}", f"{lqe_hz:.0f}"),
        ("the ideal observer's stick band", f"{ideal_band:.2f}", f"{ideal_band:.2f}"),
        ("the reduced-order PD loop's friction error", f"{error_deg:.2f}", f"{error_deg:.3f}"),
    ]


@pytest.mark.parametrize("chapter", [CH05, CH08])
def test_computed_numbers_are_printed_not_typed(notebooks, typed_ch05, typed_ch08, chapter):
    nb = notebooks[chapter]
    typed = typed_ch05 if chapter == CH05 else typed_ch08
    in_markdown, in_outputs = markdown_numbers(nb), output_numbers(nb)
    typed_in = [(what, md) for what, md, _ in typed if md in in_markdown]
    assert not typed_in, f"{chapter}: computed numbers typed into Markdown: {typed_in}"
    missing = [(what, out) for what, _, out in typed if out is not None and out not in in_outputs]
    assert not missing, f"{chapter}: computed numbers no cell prints: {missing}"


@pytest.mark.parametrize("chapter", [CH05, CH08])
def test_markdown_displays_are_checked_by_nbval(notebooks, chapter):
    """A cell that formats narrative numbers into Markdown is compared by nbval."""
    cells = [c for c in notebooks[chapter].cells
             if c.cell_type == "code" and "display(Markdown(" in c.source]
    assert cells, f"{chapter} has no computed Markdown"
    for c in cells:
        assert c.source.startswith("# NBVAL_CHECK_OUTPUT"), c.get("id")
        assert any("text/markdown" in o.get("data", {}) for o in c.outputs), c.get("id")


# --- no answer above its check ---------------------------------------------------------------

#: Numbers above a check that its tolerance accepts by coincidence: (check, number) -> why.
COINCIDENCES = {
    ("check_mode2_peak_damping", "3"): "a count or a label ('modes 3–5', 'a factor of three')",
    ("check_mode2_peak_damping", "3.0"): "a deviation in per cent (§5.4's agreement)",
}
CHECK_CALL = re.compile(r"\b(ch\d\d)\.(check_\w+)\(")


def exercises(nb):
    """(check name, check function, the numbers above its cell) for every exercise cell."""
    above: set[str] = set()
    for cell in nb.cells:
        if cell.cell_type == "code" and "# BEGIN SOLUTION" in cell.source:
            module, name = CHECK_CALL.search(cell.source).groups()
            fn = getattr({"ch05": ch05, "ch08": ch08}[module], name)
            yield name, fn, set(above)
        source = cell.source if cell.cell_type == "markdown" else ""
        above |= numbers(source) | numbers(outputs_text(cell))


@pytest.mark.parametrize("chapter", [CH05, CH08])
def test_no_answer_is_shown_above_its_check(notebooks, chapter):
    found = list(exercises(notebooks[chapter]))
    assert len(found) == 5
    given_away = []
    for name, check, above in found:
        for token in sorted(above):
            if (name, token) not in COINCIDENCES and check(float(token)).ok is True:
                given_away.append((name, token))
    assert not given_away, f"{chapter}: answers shown above their checks: {given_away}"


def test_the_coincidences_are_still_accepted_by_their_checks():
    """The list stays short and true: each coincidence is one its check really accepts."""
    for (name, token), _why in COINCIDENCES.items():
        check = getattr(ch05, name, None) or getattr(ch08, name)
        assert check(float(token)).ok is True, (name, token)

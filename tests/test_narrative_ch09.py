"""Chapter 9's narrative: numbers that come from a computation are printed by a cell, not typed
into Markdown, and no output or Markdown above an exercise's check gives its answer away.

Both tests read the committed, executed notebook (the notebooks are committed with their
outputs, and nbval checks those outputs against a fresh run).
"""
import math
import re
from pathlib import Path

import nbformat
import numpy as np
import pytest

import beamlab
from beamlab import fibre
from beamlab import fibre_report as fr
from beamlab import phase_compensation as pc
from beamlab.exercises import ch09

NOTEBOOK = Path(__file__).resolve().parent.parent / "notebooks" / "09_fibre_phase_compensation.ipynb"
P = beamlab.testbed("vt_fiber1989")
# a number not glued to other digits or a decimal point (a unit may follow after a closing $)
NUM = r"(?<![\d.]){}(?![\d])"


def _outputs(cell) -> str:
    texts = []
    for o in cell.get("outputs", []):
        if "text" in o:
            texts.append(o["text"])
        for key in ("text/plain", "text/markdown"):
            if key in o.get("data", {}):
                texts.append(o["data"][key])
    return "\n".join(texts)


@pytest.fixture(scope="module")
def nb():
    return nbformat.read(NOTEBOOK, as_version=4)


@pytest.fixture(scope="module")
def computed():
    """The computed quantities the narrative used to type, each as (what, patterns that must not
    occur in any Markdown cell, text that must occur in some cell output). The patterns give the
    number to the digits the narrative typed (with its unit where the bare digits are ambiguous);
    every value is computed here, none is typed."""
    x5 = fibre.linear_range(fr.LINEAR_RANGE_ERROR)
    mc = fibre.motor_constants(P)
    j_hub = P.hub_inertia + mc.rotor_inertia
    mantissa, exponent = f"{j_hub:.1e}".split("e")
    ratio = P.beam_inertia / j_hub
    ev = np.linalg.eigvals(fibre.fibre_plant(P, 12).A)
    w_open = np.sort(ev[ev.imag > 1e-6].imag)[0]
    w_clamped = fibre.clamped_modes(P, 1).omega_rad_s[0]
    kp, kv, k = fr.report_gains(P)
    volts_per_deg = kp * math.pi / 180
    d3 = fr.report_design(P)
    w_second_min = fr.velocity_gain_scan(P).second_pole_rad_s.min()
    w_third = d3.uncompensated[2].imag
    tau1 = 1 / abs(d3.uncompensated[0].real)
    # Exercise 9.2's solution: the lag network's phase and its parts at 1.1 rad/s
    _, zl, pl = fr.report_factors(7)
    from_zeros = np.degrees(np.angle(1.1j - zl)).sum()
    from_poles = np.degrees(np.angle(1.1j - pl)).sum()
    # Exercise 9.3's solution: the angle condition at p_1 of eq. 5 as printed
    k5, z5, p5 = fr.report_factors(5)
    phi_1 = pc.departure_angles((z5, p5), gain_sign=1 if k5 > 0 else -1).angle_deg[0]
    p1 = p5[np.argmin(np.abs(p5 - (-0.02 + 1.1j)))]
    per_origin_zero = np.degrees(np.angle(p1))
    # Exercise 9.4's solution: G's phase at the first pole, its parts, the departures
    w1 = d3.uncompensated[0].imag
    parts = [np.degrees(np.arctan(w1 / a)) for a in (2, 7, 30)]
    g1 = d3.g_phase_deg[0]
    loop3 = pc.loop_system(P, 3, kp_v_rad=kp, kv_v_s_rad=kv)
    before = pc.departure_angles(loop3, gain_sign=1).angle_deg[0]
    after = pc.departure_angles(pc.loop_system(P, 3, kp_v_rad=kp, kv_v_s_rad=kv,
                                               compensator=fr.compensator()),
                                gain_sign=1).angle_deg[0]
    # Exercise 9.5's solution: eq. 9 read with 33 rad/s, the literal pair's damping, the model
    k9, z9, p9 = fr.report_factors(9, reading="33")
    d9 = pc.departure_angles((z9, p9), gain_sign=1 if k9 > 0 else -1, max_damping=1.0).angle_deg
    _, _, p9l = fr.report_factors(9)
    zeta_low = pc.damping_ratio(p9l[np.argmin(np.abs(p9l - (-1.3 + 3.3j)))])
    w_model_2 = d3.uncompensated[1].imag

    def num(text):
        return NUM.format(re.escape(text))

    return [
        ("5 % linear range", [num(f"{x5:.2f}"), num(f"{x5:.3f}")], f"{x5:.2f}"),
        ("5 % linear range in degrees", [num(f"{math.degrees(x5):.1f}") + r"\$?\s*°"],
         f"{math.degrees(x5):.1f}"),
        ("hub inertia J_h + J_m", [rf"{re.escape(mantissa)}\s*\\times\s*10\^\{{?{int(exponent)}\}}?"],
         f"{j_hub:.3g}"),
        ("beam-to-hub inertia ratio", [num(f"{round(ratio, -2):.0f}") + r"\$?\s*times",
                                       num(f"{ratio:.0f}") + r"\$?\s*times"], f"{ratio:.0f} times"),
        ("open-loop first frequency", [num(f"{w_open:.0f}") + r"\$?\s*rad/s"], f"{w_open:.2f}"),
        ("clamped first frequency", [num(f"{w_clamped:.1f}") + r"\$?\s*rad/s"], f"{w_clamped:.2f}"),
        ("position gain k_p", [num(f"{kp:.0f}") + r"\$?\s*V/rad"], f"{kp:.6g}"),
        # the deadband itself (an input, sec. 3.5) is written "2 V" in the prose
        ("k_p times 1 deg", [num(f"{volts_per_deg:.1f}") + r"\$?\s*V\b", num(f"{volts_per_deg:.2f}")],
         f"{volts_per_deg:.2f} V"),
        ("second pair, lowest over the velocity gains", [num(f"{w_second_min:.0f}") + r"\$?\s*rad/s"],
         f"{w_second_min:.2f}"),
        ("third pair", [num(f"{w_third:.0f}") + r"\$?\s*rad/s"], f"{w_third:.2f}"),
        ("mode 1's time constant", [r"time constant[^.]*?" + num(f"{tau1:.0f}") + r"\$?\s*s\b"],
         f"time constant {tau1:.1f} s"),
        ("Ex. 9.2: lag phase", [num(f"{abs(from_zeros - from_poles):.1f}")],
         f"{from_zeros - from_poles:.1f}"),
        ("Ex. 9.2: from the zeros", [num(f"{from_zeros:.1f}")], f"{from_zeros:.1f}"),
        ("Ex. 9.2: from the poles", [num(f"{from_poles:.1f}")], f"{from_poles:.1f}"),
        ("Ex. 9.3: departure", [num(f"{phi_1:.1f}") + r"\$?\s*°"], f"{phi_1:+.1f}°"),
        ("Ex. 9.3: per zero at the origin", [r"\\times\s*" + num(f"{per_origin_zero:.0f}") + r"\$?\s*°"],
         f"\\times {per_origin_zero:.0f}°"),
        ("Ex. 9.3: angle sum", [num(f"{phi_1 + 360:.0f}")], f"{phi_1 + 360:.0f}"),
        ("Ex. 9.4: arctan(w/2)", [num(f"{parts[0]:.1f}")], f"{parts[0]:.1f}°"),
        ("Ex. 9.4: arctan(w/7)", [num(f"{parts[1]:.1f}")], f"{parts[1]:.1f}°"),
        ("Ex. 9.4: arctan(w/30)", [num(f"{parts[2]:.1f}") + r"\$?\s*°"], f"{parts[2]:.1f}°"),
        ("Ex. 9.4: G's phase", [num(f"{g1:.1f}")], f"{g1:+.1f}°"),
        ("Ex. 9.4: phase the model asks for", [num(f"{d3.required_deg[0]:.0f}") + r"\$?\s*°"],
         f"{d3.required_deg[0]:.0f}°"),
        ("Ex. 9.4: departure with G", [num(f"{after:.0f}") + r"\$?\s*°", num(f"{before + g1:.0f}") + r"\$?\s*°"],
         f"{after:+.0f}°"),
        ("Ex. 9.5: departure of mode 1", [num(f"{d9[0]:.1f}")], f"{d9[0]:+.1f}°"),
        ("Ex. 9.5: departure of mode 2", [num(f"{abs(d9[1]):.1f}")], f"{d9[1]:.1f}°"),
        ("Ex. 9.5: the literal pair's damping", [num(f"{zeta_low:.2f}")], f"{zeta_low:.2f}"),
        ("Ex. 9.5: the model's second pair", [num(f"{w_model_2:.1f}")], f"{w_model_2:.1f} rad/s"),
    ]


def test_computed_numbers_are_printed_not_typed(nb, computed):
    markdown = [c.source for c in nb.cells if c.cell_type == "markdown"]
    outputs = "\n".join(_outputs(c) for c in nb.cells if c.cell_type == "code")
    typed = [(what, pattern, md[max(0, m.start() - 40):m.end() + 20])
             for what, patterns, _ in computed for pattern in patterns for md in markdown
             for m in [re.search(pattern, md)] if m]
    assert not typed, f"computed numbers typed into Markdown: {typed}"
    missing = [(what, shown) for what, _, shown in computed if shown not in outputs]
    assert not missing, f"computed numbers no cell prints: {missing}"


def test_typed_pattern_would_be_caught(computed):
    """The patterns match the sentences the narrative used to have (so the test can fail)."""
    old = ["linear to 5 % for $|\\Delta\\Gamma| \\le 0.55$ rad.",
           "Because the hub ($J_h + J_m = 2.3\\times10^{-4}$ kg m²) is 300 times lighter",
           "vibrates almost as if pinned: 25 rad/s, not the clamped 5.8 rad/s.",
           "With $k_p = 117$ V/rad, a 1° error asks the motor for 2.0 V",
           "The second pair sits above 32 rad/s", "At the third pair (100 rad/s)",
           "(mode 1's time constant is about 8 s)", "*Solution.* $-136.9°$",
           "$\\sin x/x = 0.95$ at $x = 0.552$ rad (31.6°)", "*Solution.* About $+3.1°$.",
           "contribute $3 \\times 91°$", "$180 + 273 - 90 + \\dots \\approx 363 \\equiv 3°$",
           "$68.2° - 35.5° - 9.5° = +23.2°$", "the 95° our model asks for", "turn it to 108°",
           "About $+85.4°$", "departs at about $-91.8°$", "\\approx 0.37$", "5.0 and 33.8 rad/s"]
    caught = {what for what, patterns, _ in computed for pattern in patterns
              for text in old if re.search(pattern, text)}
    never_typed = {"Ex. 9.2: from the zeros", "Ex. 9.2: from the poles"}   # it typed wrong ones
    assert caught == {what for what, _, _ in computed} - never_typed


NUMBER = re.compile(r"[-+−]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def test_no_answer_above_its_check(nb):
    """No Markdown and no output above an exercise's check holds a number the check accepts
    (either sign): the answer is not given away to the precision the exercise asks. Cells
    tagged `solution` are left out of the student edition and do not count."""
    checks = [(i, m.group(1)) for i, c in enumerate(nb.cells) if c.cell_type == "code"
              for m in [re.search(r"ch09\.(check_\w+)\(", c.source)] if m]
    assert len(checks) == 5
    for i, name in checks:
        check = getattr(ch09, name)
        expected = float(check.expected().value)
        shown = []
        for c in nb.cells[:i]:
            if "solution" in c.metadata.get("tags", []):
                continue
            text = c.source if c.cell_type == "markdown" else _outputs(c)
            for m in NUMBER.finditer(text):
                value = float(m.group().replace("−", "-"))
                for v in (value, -value):
                    if abs(v - expected) <= 0.01 * abs(expected) + 0.5 and check(v).ok:
                        shown.append(text[max(0, m.start() - 60):m.end() + 10])
        assert not shown, f"{name}'s answer appears above its check: {shown}"


def test_questions_state_their_precision_and_why_parts_have_hint_and_model_answer(nb):
    """Ex 9.1 asks for 3 significant figures, 9.2–9.5 for one decimal place, as their checks
    accept; the parts of 9.4 and 9.5 answered in words are their own cells, each followed by
    its hint and a markdown model answer tagged ``solution``."""
    cells = nb.cells
    md = {m.group(1): c.source for c in cells if c.cell_type == "markdown"
          for m in [re.search(r"\*\*(Exercise 9\.\d\.)\*\*", c.source)] if m}
    assert "3 significant figures" in md["Exercise 9.1."]
    assert ch09.check_linear_range.expected().sig_figs == 3
    for n, check in ((2, ch09.check_lag_phase), (3, ch09.check_cofs_departure),
                     (4, ch09.check_first_pole_compensator_phase),
                     (5, ch09.check_slewing_departure)):
        assert "1 decimal" in md[f"Exercise 9.{n}."] and check.expected().decimals == 1
    for n in (4, 5):
        i = next(j for j, c in enumerate(cells) if c.cell_type == "markdown"
                 and c.source.lstrip().startswith(f"**Exercise 9.{n}, why.**"))
        assert cells[i + 1].source.strip() == f'ch09.hint("Exercise 9.{n}")'
        assert cells[i + 2].cell_type == "markdown"
        assert "solution" in cells[i + 2].metadata.get("tags", [])


def test_the_explorer_text_says_the_limit_works_at_the_default(nb):
    from beamlab.interactive.fibre import DEFAULT_SATURATION, DEFAULT_SLEW_DEG
    text = next(c.source for c in nb.cells if c.cell_type == "markdown"
                and "## 9.6" in c.source)
    assert f"{DEFAULT_SLEW_DEG:g}° slew" in text and f"±{DEFAULT_SATURATION} V" in text

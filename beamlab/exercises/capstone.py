"""Self-check of the capstone (notebook ``08b_capstone_design``): does the student's own
controller meet the stated specification on the thesis testbed with its hardware?

The check builds the law from the student's :class:`beamlab.capstone.CapstoneDesign`, judges
it by :func:`beamlab.capstone.capstone_report` (the 45° step on five true flexible modes,
12-bit converters, hub friction, the compensator in Tustin form at 500 Hz) and
:func:`beamlab.capstone.assess`, and says item by item what passes and what fails, with the
numbers and their units. Nothing is typed in: every number is computed.
"""
from __future__ import annotations

import math

from ..capstone import CapstoneDesign, Specification, SPEC, assess, capstone_report, thesis_design
from ..params import testbed
from . import CheckResult, Expected, Hints, exercise, not_done, pending

__all__ = ["EXERCISE", "HINT", "HINTS", "check_design", "hint"]

#: The exercise's label (the notebook's "Exercise 8b.1 (the capstone)").
EXERCISE = "Exercise 8b.1"

#: The hint shown with a verdict that is not "correct".
HINT = ("work one item at a time, as the notebook's 'How to approach it' says. Rise too slow: "
        "raise omega_r_hz or lower zeta_r a little. D/A saturated: the first command is about "
        "p x 512 AD (45 deg in AD units) plus the SPR row's share, so lower omega_r_hz (p grows "
        "as omega_r squared) or alpha0. Mode 2 not doubled: raise alpha0 or the mode-2 weight "
        "relative[1]. Unstable: try the ideal observer first to tell the law from the observer, "
        "then a slower pole placement (speed 1-1.5) or a larger LQE noise ratio; with the "
        "reduced-order observer keep the speed near 0.5.")


#: The folded hints of the capstone's exercises (8b.2 is asked in words).
HINTS = {
    EXERCISE: HINT,
    "Exercise 8b.2": ("look at which of the three stability tests of §2 fails, at the frequency "
                      "of the sampled loop's unstable pole (which mode is it, and does the "
                      "controller know it?), and at what a zero-order hold and the sampling do "
                      "to the phase at that frequency."),
}


#: ``hint("Exercise N.M")``: the folded hint of one of the capstone's exercises.
hint = Hints("the capstone", HINTS)


def _example_design() -> Expected:
    """A design that meets :data:`beamlab.capstone.SPEC` (the notebook's solution: the
    registry's right answer; a test checks that it passes)."""
    return Expected(CapstoneDesign(omega_r_hz=0.6, zeta_r=0.8, spr="coupled", alpha0=0.5,
                                   relative=(20.0, 60.0, 80.0), observer="place", speed=1.5),
                    kind="design")


def _same_as(a: CapstoneDesign, b: CapstoneDesign, rtol: float = 1e-3) -> bool:
    """Whether two designs make the same law (numbers within ``rtol``; the unused ones of the
    observer and the SPR loop do not count)."""
    def close(x, y):
        return abs(x - y) <= rtol * max(abs(x), abs(y))

    if (a.spr, a.observer) != (b.spr, b.observer):
        return False
    same = close(a.omega_r_hz, b.omega_r_hz) and close(a.zeta_r, b.zeta_r)
    if a.spr != "none":
        same = same and close(a.alpha0, b.alpha0) and all(
            close(x, y) for x, y in zip(a.relative, b.relative))
    if a.observer in ("place", "reduced"):
        same = same and close(a.speed, b.speed)
    if a.observer == "lqe":
        same = same and close(a.noise_ratio, b.noise_ratio)
    return same


@exercise(EXERCISE, expected=_example_design)
def check_design(design, spec: Specification | None = None) -> CheckResult:
    """The capstone: does ``design`` meet ``spec`` on the thesis testbed, with the hardware?

    Parameters
    ----------
    design : CapstoneDesign
        The student's design; ``...`` or None means not done yet.
    spec : Specification, optional
        The specification the notebook states (default :data:`beamlab.capstone.SPEC`: 90 %
        rise under 1.5 s, peak |D/A command| ≤ 2047 AD, mode 2's damping at least twice PD
        alone's, stable with the hardware effects).

    Returns
    -------
    CheckResult
        Correct if every item passes (each listed with its numbers); not yet right with the
        items that fail and pass, or with what is wrong with the design object; not done yet.
    """
    if not_done(design):
        return pending(EXERCISE, HINT)
    spec = SPEC if spec is None else spec
    if not isinstance(spec, Specification):
        return CheckResult(EXERCISE, False, f"spec should be a Specification(...), not "
                           f"{type(spec).__name__}.", HINT)
    if not isinstance(design, CapstoneDesign):
        return CheckResult(EXERCISE, False, "the design should be a CapstoneDesign(omega_r_hz=..., "
                           "zeta_r=..., spr=..., alpha0=..., relative=(...), observer=..., ...), "
                           f"not {type(design).__name__} {design!r}.", HINT)
    p = testbed("hughes1992")
    if _same_as(design, thesis_design(p)):
        return CheckResult(EXERCISE, False, "that is the thesis's own design, evaluated in the "
                           "notebook as the reference: the capstone asks for a design of your "
                           "own. Change at least one choice and judge it again.", HINT)
    try:
        report = capstone_report(p, design)
    except ValueError as err:
        return CheckResult(EXERCISE, False, f"the law cannot be built from this design: {err}",
                           HINT)
    items = assess(report, spec)
    lines = "; ".join(f"{'pass' if i.ok else 'FAIL'} {i.name}: {i.text}" for i in items)
    failed = [i.name for i in items if not i.ok]
    if not failed:
        extra = (f" Margins at the plant input: gain {report.gain_margin:.3g}, stability "
                 f"margin {report.stability_margin:.3f}" if math.isfinite(report.gain_margin)
                 else f" Margins at the plant input: gain inf, stability margin "
                 f"{report.stability_margin:.3f}")
        return CheckResult(EXERCISE, True, f"your design meets the specification. {lines}."
                           + extra + ".")
    return CheckResult(EXERCISE, False, f"not yet: {', '.join(failed)} "
                       f"{'fails' if len(failed) == 1 else 'fail'}. {lines}.", HINT)

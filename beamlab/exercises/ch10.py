"""Self-checks for chapter 10, PZT actuation, LQR and drive-train non-linearities (drive-train
paper, seed 002). Every expected value is computed here from ``data/rpi_pzt1994.toml``."""
from __future__ import annotations

import numpy as np

from .. import published
from ..params import testbed
from ..pzt import clamped_free_modes, placement, table_b_implied
from . import CheckResult, check_number, near

__all__ = ["check_table1_site", "check_table_b_thickness", "check_stuck_error",
           "check_torsional_frequency"]


def _p():
    return testbed("rpi_pzt1994")


def check_table1_site(x_cm) -> CheckResult:
    """Exercise 10.1: the interior |strain| maximum of the superposed modes 1–3 nearest the
    clamp (Table 1's x_2), in cm from the clamped end, with unit-tip shapes."""
    p = _p()
    expected = float(placement(p, 3).x_m[1] * 100)
    res = check_number("Exercise 10.1", x_cm, expected, unit="cm", atol=0.05,
                       hint="evaluate beamlab.pzt.superposed_strain(p, 3, x) on a fine grid of "
                            "x in [0, l], take |strain|, and find its first local maximum after "
                            "the clamp (in cm: multiply metres by 100).")
    if res.ok is False:
        # The sum of |ψ_i''| (no signs) peaks elsewhere: a common slip.
        x = np.linspace(0.0, p.length, 20001)
        abs_sum = np.abs(clamped_free_modes(p, 3).shape(x, 2)[1:]).sum(axis=0)
        inner = np.nonzero((abs_sum[1:-1] > abs_sum[:-2]) & (abs_sum[1:-1] >= abs_sum[2:]))[0]
        if inner.size and near(x_cm, x[inner[0] + 1] * 100, 2e-3):
            return CheckResult(res.exercise, False, "that is the maximum of the sum of |ψ_i''|: "
                               "superpose the signed curvatures (all tips +1), then take the "
                               "absolute value.", res.hint)
    return res


def check_table_b_thickness(thickness_m) -> CheckResult:
    """Exercise 10.2: the beam thickness [m] that alone would give Table B's fundamental
    with Table C's other values (clamped-free, eq. 13)."""
    p = _p()
    f1 = published.load("rpi_pzt1994_tableB").value("mode", 1, "f_hz")
    imp = table_b_implied(p, f1)
    expected = imp.thickness_needed_m
    return check_number("Exercise 10.2", thickness_m, expected, unit="m", rtol=2e-3,
                        hint="f_1 is proportional to t (eq. 13: sqrt(E I / rho A) = t sqrt(E / "
                             "12 rho)), so scale 1/8 in by Table B's f_1 over the clamped-free "
                             "f_1 from Table C.",
                        mistakes=[(p.thickness * imp.factor**2, "that scales t by the square "
                                   "of the frequency ratio: the frequency is linear in t.")])


def check_stuck_error(error_deg) -> CheckResult:
    """Exercise 10.3: the largest hub-angle error [deg] at which the paper's PD loop (k_p per
    degree) cannot break the hub free of Table A's static friction."""
    p = _p()
    o = p.other
    expected = float(o["static_friction"].value
                     / (p.amp_motor_gain_nm_per_v * o["pd_proportional_gain"].value))
    dynamic = float(o["dynamic_friction"].value
                    / (p.amp_motor_gain_nm_per_v * o["pd_proportional_gain"].value))
    return check_number("Exercise 10.3", error_deg, expected, unit="deg", rtol=2e-3,
                        hint="at rest the PD torque is k_motor k_amp k_p e; it must exceed "
                             "mu_static (Table A) to move the hub.",
                        mistakes=[(dynamic, "that uses the dynamic friction: a hub at rest is "
                                            "held by the static one.")])


def check_torsional_frequency(freq_hz) -> CheckResult:
    """Exercise 10.4: the frequency [Hz] of the rigid hub + beam (I_tot) swinging on the
    drive-train compliance 0.14 mrad/(N m) with the motor held."""
    p = _p()
    o = p.other
    R, L = o["hub_radius"].value, p.length
    i_tot = p.hub_inertia + p.mass_per_length * ((R + L) ** 3 - R**3) / 3.0
    k = 1.0 / o["compliance"].value
    expected = float(np.sqrt(k / i_tot) / (2 * np.pi))
    return check_number("Exercise 10.4", freq_hz, expected, unit="Hz", rtol=2e-3,
                        hint="k = 1/compliance in N m/rad; I_tot = I_hub + rho A ((R+l)^3 - "
                             "R^3)/3; f = sqrt(k / I_tot) / (2 pi).",
                        mistakes=[(float(np.sqrt(k / p.hub_inertia) / (2 * np.pi)),
                                   "that leaves out the beam's inertia about the spindle "
                                   "(Table C).")])

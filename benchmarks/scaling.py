r"""How the kernel-side cost of the workbook grows with the model.

For 5, 10, 20 and 50 flexible modes (2(n+1) states) this times what the notebooks do with a
model of that size:

* ``beamlab.modes(p, n)``: the modes with hub inertia (thesis eqs 3.3–3.11), with the root
  cache cleared (a first call) and with it warm (a repeated call);
* ``beamlab.plant(p, n, units="ad", normalisation="hub_angle", damping=…)``: the modal
  state-space plant (eqs 3.13–3.15, 3.67–3.74);
* a 500-gain root locus of the thesis's hub PD loop by ``control.root_locus_map``, and, for
  reference, the same 500 closed-loop eigenvalue problems solved on the state-space model;
* an 8 s, 500 Hz (4001-sample) closed-loop step response by ``control.forced_response``, of the
  continuous loop and of its Tustin discretisation (``control.c2d`` included in the time);

and, separately, the resident memory of one kernel after it has run every chapter notebook in
turn (:func:`chapter_memory`). Speed is measured here only, never asserted in tests.

The loop is the thesis's hub PD (Table 4.1, controller units): the plant's input is the D/A
command and the loop output is :math:`y = p\,\psi + d\,\dot\psi` (hub angle and rate in AD
units); the root locus scales that loop by :math:`k \in [0, 5]` (500 gains, :math:`k = 1` is
the published design) and the simulation closes :math:`u = r - y` for a unit-step reference.

Run ``python benchmarks/scaling.py [--json] [--quick] [--skip-memory]``; the lead's benchmark
imports :func:`run_scaling`, :func:`chapter_memory` and :func:`machine_info`.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import sys
import time
import warnings
from pathlib import Path
from typing import Callable

import control as ct
import numpy as np
import scipy

import beamlab
from beamlab import published

__all__ = ["MODEL_SIZES", "LOCUS_GAINS", "SIM_DURATION_S", "SIM_RATE_HZ", "damping_ratios",
           "pd_gains", "time_call", "run_scaling", "chapter_memory", "machine_info",
           "format_scaling", "format_memory", "format_machine", "main"]

#: Flexible-mode counts of the scaling table (the issue's 5, 10, 20 and 50).
MODEL_SIZES = (5, 10, 20, 50)
#: Gains of the root locus: k scales the whole PD loop, k = 1 is the published design.
LOCUS_GAINS = np.linspace(0.0, 5.0, 500)
#: The closed-loop simulation: 8 s at 500 Hz (4001 samples, both ends included).
SIM_DURATION_S = 8.0
SIM_RATE_HZ = 500.0

NOTEBOOKS_DIR = Path(__file__).resolve().parent.parent / "notebooks"

# Operation key -> (label, expected growth, its exponent in n, one-line reason).
_EXPECTED = {
    "modes_cold": (
        "modes() first call", "O(n^2)", 2,
        "root bracketing O(n) + n 4x4 SVDs O(n) + quadrature on O(n) nodes for n modes O(n^2)"),
    "modes_cached": (
        "modes() roots cached", "O(n^2)", 2,
        "as above without the root search: n 4x4 SVDs O(n) + the O(n^2) quadrature "
        "(its m = O(n) Gauss-Legendre nodes are cached per m by beamlab.beam)"),
    "plant": (
        "plant()", "O(n^2)", 2,
        "modes() (roots cached) + filling dense A, B, C of size 2(n+1): O(n^2)"),
    "locus_ct": (
        "root_locus_map, 500 gains", "O(n^3)", 3,
        "ss->tf O(n^3) once, then 500 companion eigenproblems of size 2(n+1): O(n^3) each"),
    "locus_eig": (
        "500 x eigvals(A - kBC) (reference)", "O(n^3)", 3,
        "500 dense eigenproblems of size 2(n+1): O(n^3) each, the locus's own linear algebra"),
    "sim_ct": (
        "forced_response, continuous", "O(N n^2)", 2,
        "one expm O(n^3) + N = 4000 dense mat-vec steps O(N n^2); N fixed, so n^2"),
    "sim_tustin": (
        "c2d tustin + forced_response", "O(N n^2)", 2,
        "c2d solve O(n^3) + scipy dlsim's N = 4000 dense mat-vec steps O(N n^2)"),
}
# A measured exponent above the expected one by more than this is flagged.
_FLAG_MARGIN = 0.3


def damping_ratios(params: beamlab.Testbed, n_flex: int) -> tuple[np.ndarray, str]:
    """Damping ratios for ``n_flex`` flexible modes, and a sentence saying where they come from.

    The measured ratios (thesis Table 3.1) for the modes that have one; beyond them the
    smallest measured ratio (the least damped, so the hardest case for the loop).

    Parameters
    ----------
    params : beamlab.Testbed
        The testbed, with ``measured_damping_ratio``.
    n_flex : int
        Number of flexible modes.

    Returns
    -------
    zeta : ndarray, shape (n_flex,)
        One ratio per flexible mode.
    note : str
        Where the ratios come from, for the printed output.
    """
    measured = np.asarray(params.measured_damping_ratio, dtype=float)
    k = len(measured)
    if n_flex <= k:
        return measured[:n_flex].copy(), f"measured damping ratios of modes 1-{n_flex}"
    zeta = np.concatenate([measured, np.full(n_flex - k, measured.min())])
    note = (f"measured damping ratios for modes 1-{k}; modes {k + 1}-{n_flex} take the "
            f"smallest measured ratio, {measured.min():g}")
    return zeta, note


def pd_gains() -> tuple[float, float]:
    """The thesis's hub PD gains (p, d) of Table 4.1, in controller units."""
    table = published.load("hughes1992_table4_1")
    return float(table.rows[0]["p"]), float(table.rows[0]["d"])


def time_call(fn: Callable[[], object], repeats: int = 7, *, min_total_s: float = 0.5,
              max_repeats: int = 200, setup: Callable[[], object] | None = None) -> dict:
    """Median wall time of ``fn()`` by ``time.perf_counter``, after one warm-up call.

    Fast calls are repeated more often: enough runs to fill ``min_total_s``, at least
    ``repeats`` and at most ``max_repeats``.

    Parameters
    ----------
    fn : callable
        Called without arguments; its result is discarded.
    repeats : int
        The fewest timed runs.
    min_total_s : float
        Timed runs are added until they would take about this long in all.
    max_repeats : int
        The most timed runs.
    setup : callable, optional
        Called before every run (warm-up included), outside the timed span.

    Returns
    -------
    dict
        ``ms`` (median), ``min_ms``, ``max_ms`` and ``runs``.
    """
    if setup is not None:
        setup()
    start = time.perf_counter()
    fn()
    warm = time.perf_counter() - start
    runs = max(repeats, min(max_repeats, int(min_total_s / max(warm, 1e-9))))
    times = []
    for _ in range(runs):
        if setup is not None:
            setup()
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return {"ms": 1e3 * statistics.median(times), "min_ms": 1e3 * min(times),
            "max_ms": 1e3 * max(times), "runs": runs}


def _clear_root_cache() -> None:
    """Empty beamlab's cache of characteristic-equation roots, if it has one."""
    roots = getattr(beamlab.beam, "characteristic_roots", None)
    if hasattr(roots, "cache_clear"):
        roots.cache_clear()


def _models(params: beamlab.Testbed, n_flex: int, p: float, d: float) -> dict:
    """The plant, the PD loop transfer and the closed loop for ``n_flex`` flexible modes."""
    zeta, _ = damping_ratios(params, n_flex)
    sensed = beamlab.plant(params, n_flex, units="ad", normalisation="hub_angle",
                           damping=zeta, outputs=["hub_angle", "hub_rate"])
    pd = np.array([[p, d]])
    # The SISO loop from command to y = p·ψ + d·ψ̇, and the loop closed by u = r − y.
    loop = ct.ss(sensed.A, sensed.B, pd @ sensed.C, pd @ sensed.D, inputs=["command"],
                 outputs=["y"], name="pd_loop")
    closed = ct.feedback(sensed, ct.ss([], [], [], pd))
    return {"zeta": zeta, "loop": loop, "closed": closed}


def _locus_eig(loop: ct.StateSpace, gains: np.ndarray) -> np.ndarray:
    """Closed-loop poles eig(A − k·B·C) for every gain (the locus's own linear algebra)."""
    A, BC = loop.A, loop.B @ loop.C
    return np.array([np.linalg.eigvals(A - k * BC) for k in gains])


def _locus_check(loop: ct.StateSpace, locus) -> float:
    """Largest distance from a root_locus_map pole at k = 1 to the nearest eig(A − BC),
    relative to max(1, |pole|): how far the polynomial route has drifted."""
    k = int(np.argmin(np.abs(locus.gains - 1.0)))
    eig = np.linalg.eigvals(loop.A - locus.gains[k] * loop.B @ loop.C)
    poles = np.asarray(locus.loci[k])
    dist = np.abs(poles[:, None] - eig[None, :]).min(axis=1)
    return float(np.max(dist / np.maximum(1.0, np.abs(poles))))


def _tf_finite(loop: ct.StateSpace) -> bool:
    """Whether the loop's transfer-function coefficients are all finite."""
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        tf = ct.tf(loop)
    return bool(np.isfinite(tf.num[0][0]).all() and np.isfinite(tf.den[0][0]).all())


def _exponent(t_small: float | None, t_large: float | None, ratio: float) -> float | None:
    if not t_small or not t_large:
        return None
    return math.log(t_large / t_small) / math.log(ratio)


def run_scaling(repeats: int = 7, sizes=MODEL_SIZES, *, min_total_s: float = 0.5,
                testbed: str = "hughes1992") -> dict:
    """Time the workbook's model-size-dependent operations at each size.

    Parameters
    ----------
    repeats : int
        Fewest timed runs per operation (median reported); fast ones get more.
    sizes : sequence of int
        Flexible-mode counts; the growth exponent is taken between 10 and 50 when both are
        there, else between the smallest and the largest.
    min_total_s : float
        Fast operations are repeated until their timed runs fill about this long.
    testbed : str
        The parameter set.

    Returns
    -------
    dict
        ``n_flex``, ``state_dim``, ``damping``, ``loop``, ``simulation``, ``exponent_between``
        and ``operations``: one dict per operation with ``key``, ``label``, ``expected``,
        ``expected_exponent``, ``why``, ``ms`` (median, one per size, ``None`` where it
        failed), ``min_ms`` (fastest run), ``runs``, ``errors``, ``exponent`` (of the medians,
        over ``exponent_span``: 10 to 50, or to the largest size that ran), ``exponent_min``
        (of the fastest runs) and ``faster_than_expected`` (both exponents
        above the expected one by more than ``flag_margin``); ``locus_check`` gives
        root_locus_map's drift from the state-space eigenvalues at k = 1.
    """
    sizes = tuple(int(n) for n in sizes)
    params = beamlab.testbed(testbed)
    p, d = pd_gains()
    n_samples = int(round(SIM_DURATION_S * SIM_RATE_HZ)) + 1
    t = np.linspace(0.0, SIM_DURATION_S, n_samples)
    step = np.ones_like(t)
    dt = 1.0 / SIM_RATE_HZ

    ops = {key: {"key": key, "label": lab, "expected": exp, "expected_exponent": e, "why": why,
                 "ms": [], "min_ms": [], "runs": [], "errors": {}}
           for key, (lab, exp, e, why) in _EXPECTED.items()}
    locus_check: dict[int, float | None] = {}

    def record(key: str, n: int, fn: Callable[[], object], setup=None, reps=repeats) -> None:
        try:
            res = time_call(fn, reps, min_total_s=min_total_s, setup=setup)
        except Exception as exc:            # a failure is a result: report it, go on
            ops[key]["ms"].append(None)
            ops[key]["min_ms"].append(None)
            ops[key]["runs"].append(0)
            ops[key]["errors"][n] = f"{type(exc).__name__}: {exc}"
        else:
            ops[key]["ms"].append(res["ms"])
            ops[key]["min_ms"].append(res["min_ms"])
            ops[key]["runs"].append(res["runs"])

    for n in sizes:
        zeta, _ = damping_ratios(params, n)
        record("modes_cold", n, lambda: beamlab.modes(params, n), setup=_clear_root_cache)
        record("modes_cached", n, lambda: beamlab.modes(params, n))
        record("plant", n, lambda: beamlab.plant(params, n, units="ad",
                                                 normalisation="hub_angle", damping=zeta))
        models = _models(params, n, p, d)
        loop, closed = models["loop"], models["closed"]
        record("locus_ct", n, lambda: ct.root_locus_map(loop, LOCUS_GAINS))
        try:
            locus_check[n] = _locus_check(loop, ct.root_locus_map(loop, LOCUS_GAINS))
        except Exception:
            locus_check[n] = None
            if n in ops["locus_ct"]["errors"] and not _tf_finite(loop):
                ops["locus_ct"]["errors"][n] += (
                    " - the loop's transfer function, whose polynomials root_locus_map roots, "
                    "has non-finite coefficients (float64 overflow)")
        record("locus_eig", n, lambda: _locus_eig(loop, LOCUS_GAINS))
        record("sim_ct", n, lambda: ct.forced_response(closed, t, step))
        record("sim_tustin", n, lambda: ct.forced_response(
            ct.c2d(closed, dt, method="tustin"), t, step))

    lo, hi = (10, 50) if {10, 50} <= set(sizes) else (min(sizes), max(sizes))
    for op in ops.values():
        median, fastest = dict(zip(sizes, op["ms"])), dict(zip(sizes, op["min_ms"]))
        # Where the largest size failed, the exponent runs to the largest size that ran.
        top = max((n for n in sizes if lo < n <= hi and median.get(n)), default=hi)
        op["exponent_span"] = [lo, top]
        op["exponent"] = _exponent(median.get(lo), median.get(top), top / lo)
        op["exponent_min"] = _exponent(fastest.get(lo), fastest.get(top), top / lo)
        # Flagged only when the medians and the fastest runs agree, so that another process
        # stealing the CPU during some runs cannot raise a flag on its own.
        limit = op["expected_exponent"] + _FLAG_MARGIN
        op["faster_than_expected"] = all(x is not None and x > limit
                                         for x in (op["exponent"], op["exponent_min"]))
        op["errors"] = {str(k): v for k, v in op["errors"].items()}

    _, damping_note = damping_ratios(params, max(sizes))
    return {
        "testbed": testbed,
        "n_flex": list(sizes),
        "state_dim": [2 * (n + 1) for n in sizes],
        "repeats_min": repeats,
        "damping": damping_note,
        "loop": (f"hub PD of Table 4.1 (p = {p:g}, d = {d:g}, controller units): loop "
                 f"command -> y = p*hub_angle + d*hub_rate; root locus over k = "
                 f"linspace(0, 5, {LOCUS_GAINS.size}) scaling the loop (k = 1: published)"),
        "simulation": (f"u = r - y, unit step r, {SIM_DURATION_S:g} s at {SIM_RATE_HZ:g} Hz "
                       f"({n_samples} samples); Tustin row includes control.c2d"),
        "exponent_between": [lo, hi],
        "flag_margin": _FLAG_MARGIN,
        "locus_check": {str(k): v for k, v in locus_check.items()},
        "operations": list(ops.values()),
    }


def _rss_mib(pid: int) -> dict:
    """Resident (VmRSS) and peak resident (VmHWM) memory of a process [MiB].

    psutil where it is installed (it is not in environment.txt); else /proc/<pid>/status.
    """
    try:
        import psutil
    except ImportError:
        out = {}
        with open(f"/proc/{pid}/status", encoding="ascii") as fh:
            for line in fh:
                key, _, value = line.partition(":")
                if key in ("VmRSS", "VmHWM"):
                    out["rss_mib" if key == "VmRSS" else "peak_mib"] = \
                        int(value.split()[0]) / 1024.0          # the file says kB
        out["source"] = f"/proc/{pid}/status"
        return out
    info = psutil.Process(pid).memory_info()
    out = {"rss_mib": info.rss / 2**20, "source": "psutil"}
    try:
        with open(f"/proc/{pid}/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    out["peak_mib"] = int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return out


def _kernel_pid(km) -> int:
    provisioner = getattr(km, "provisioner", None)
    process = getattr(provisioner, "process", None)
    if process is not None and getattr(process, "pid", None):
        return int(process.pid)
    return int(km.kernel.pid)


def chapter_memory(notebooks=None, *, timeout: int = 900, kernel_name: str = "python3") -> dict:
    """Run every chapter notebook in one fresh kernel and read the kernel's resident memory.

    The notebooks run one after another in the same kernel (each through its own
    ``nbclient.NotebookClient`` on the shared kernel manager), with the notebooks folder as
    the working directory, as a student who opens them in turn would leave the kernel.

    Parameters
    ----------
    notebooks : sequence of path, optional
        The notebooks, in order; default every ``*.ipynb`` in ``notebooks/``, sorted.
    timeout : int
        Per-cell timeout [s].
    kernel_name : str
        The Jupyter kernel.

    Returns
    -------
    dict
        ``baseline`` (the fresh kernel), ``after`` (one entry per notebook: ``notebook``,
        ``rss_mib``, ``peak_mib``, ``seconds``, ``error``), ``final`` and ``source``.
    """
    import nbformat
    from jupyter_client import KernelManager
    from nbclient import NotebookClient

    if notebooks is None:
        notebooks = sorted(NOTEBOOKS_DIR.glob("*.ipynb"))
    notebooks = [Path(nb).resolve() for nb in notebooks]
    cwd = notebooks[0].parent if notebooks else NOTEBOOKS_DIR
    km = KernelManager(kernel_name=kernel_name)
    km.start_kernel(cwd=str(cwd))
    try:
        pid = _kernel_pid(km)
        warm = km.client()
        warm.start_channels()
        warm.wait_for_ready(timeout=120)
        warm.stop_channels()
        baseline = _rss_mib(pid)
        after = []
        for path in notebooks:
            nb = nbformat.read(path, as_version=4)
            client = NotebookClient(nb, km=km, timeout=timeout, kernel_name=kernel_name,
                                    resources={"metadata": {"path": str(path.parent)}})
            error = None
            start = time.perf_counter()
            try:
                client.execute()
            except Exception as exc:        # report the notebook that failed, run the rest
                error = f"{type(exc).__name__}: {str(exc).strip().splitlines()[-1]}" \
                    if str(exc).strip() else type(exc).__name__
            finally:
                if client.kc is not None:
                    client.kc.stop_channels()
            seconds = time.perf_counter() - start
            mem = _rss_mib(pid)
            after.append({"notebook": path.name, "rss_mib": mem.get("rss_mib"),
                          "peak_mib": mem.get("peak_mib"), "seconds": seconds, "error": error})
        final = _rss_mib(pid)
    finally:
        km.shutdown_kernel(now=True)
    return {"kernel": kernel_name, "pid": pid, "cwd": str(cwd), "baseline": baseline,
            "after": after, "final": final, "source": final.get("source")}


def _cpu_model() -> str | None:
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as fh:
            for line in fh:
                key, _, value = line.partition(":")
                if key.strip() in ("model name", "Model", "cpu model", "Hardware"):
                    return value.strip()
    except OSError:
        pass
    return platform.processor() or None


def _blas() -> dict | None:
    """numpy's BLAS/LAPACK as its build configuration names them."""
    try:
        config = np.show_config(mode="dicts")
        deps = config.get("Build Dependencies", {})
        return {k: {"name": v.get("name"), "version": v.get("version")}
                for k, v in deps.items() if k in ("blas", "lapack")}
    except Exception:
        return None


def machine_info() -> dict:
    """The machine and software the numbers were measured on.

    Returns
    -------
    dict
        ``platform``, ``cpu``, ``cores`` (logical) and ``cores_usable`` (this process's
        affinity), ``python``, the versions of numpy, scipy, control and beamlab, numpy's BLAS,
        and any ``OPENBLAS_*`` / ``OMP_NUM_THREADS`` / ``MKL_NUM_THREADS`` variables set.
    """
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = os.cpu_count()
    env = {k: v for k, v in sorted(os.environ.items())
           if k.startswith("OPENBLAS") or k in ("OMP_NUM_THREADS", "MKL_NUM_THREADS")}
    return {
        "platform": platform.platform(),
        "cpu": _cpu_model(),
        "cores": os.cpu_count(),
        "cores_usable": usable,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "control": ct.__version__,
        "beamlab": getattr(beamlab, "__version__", None),
        "blas": _blas(),
        "env": env,
    }


def _fmt_ms(ms: float | None) -> str:
    if ms is None:
        return "failed"
    return f"{ms:.3g}" if ms < 100 else f"{ms:.0f}"


def format_scaling(result: dict) -> str:
    """The scaling table of :func:`run_scaling` as text (median, and fastest run below it)."""
    sizes, lo, hi = result["n_flex"], *result["exponent_between"]
    label_w = max(len(op["label"]) for op in result["operations"]) + 2
    head = (f"{'operation [ms]':<{label_w}}"
            + "".join(f"{f'n={n}':>10}" for n in sizes)
            + f"{f'exp {lo}->{hi}':>16}{'expected':>11}")
    dims = (f"{'state dimension 2(n+1)':<{label_w}}"
            + "".join(f"{dim:>10}" for dim in result["state_dim"]))
    lines = [head, dims, "-" * len(head)]
    for op in result["operations"]:
        flag = "  <-- FASTER THAN EXPECTED" if op["faster_than_expected"] else ""
        for name, key, exp_key in (("median", "ms", "exponent"), ("min", "min_ms", "exponent_min")):
            exp = "-" if op[exp_key] is None else f"{op[exp_key]:.2f}"
            if op[exp_key] is not None and op["exponent_span"] != [lo, hi]:
                exp = f"{exp} ({op['exponent_span'][0]}->{op['exponent_span'][1]})"
            label = op["label"] if name == "median" else "  (fastest run)"
            lines.append(f"{label:<{label_w}}" + "".join(f"{_fmt_ms(m):>10}" for m in op[key])
                         + f"{exp:>16}" + (f"{op['expected']:>11}{flag}" if name == "median"
                                           else ""))
    lines.append("")
    lines.append("runs per cell (median of): " + "; ".join(
        f"{op['key']} {'/'.join(str(r) for r in op['runs'])}" for op in result["operations"]))
    lines.append("")
    lines.append("expected growth:")
    for op in result["operations"]:
        lines.append(f"  {op['label']}: {op['expected']} - {op['why']}")
    errors = [(op["label"], n, msg) for op in result["operations"]
              for n, msg in op["errors"].items()]
    if errors:
        lines.append("")
        lines.append("failures:")
        lines.extend(f"  {label}, n={n}: {msg}" for label, n, msg in errors)
    lines.append("")
    drift = ", ".join(f"n={n}: " + ("failed" if v is None else f"{v:.1e}")
                      for n, v in result["locus_check"].items())
    lines.append("root_locus_map drift from eig(A - BC) at k = 1 "
                 f"(max |pole error| / max(1, |pole|)): {drift}")
    lines.append(f"damping: {result['damping']}")
    lines.append(f"loop: {result['loop']}")
    lines.append(f"simulation: {result['simulation']}")
    flagged = [op["label"] for op in result["operations"] if op["faster_than_expected"]]
    lines.append("flagged (median and fastest-run exponents both above the expected one by > "
                 f"{result['flag_margin']}): "
                 + (", ".join(flagged) if flagged else "none"))
    return "\n".join(lines)


def format_memory(mem: dict) -> str:
    """The chapter-memory table of :func:`chapter_memory` as text."""
    def mib(x):
        return "-" if x is None else f"{x:.1f}"
    lines = [f"kernel memory, all chapters in one kernel ({mem['kernel']}, "
             f"source {mem['source']}):",
             f"  {'after':<28}{'RSS MiB':>10}{'peak MiB':>10}{'s':>8}",
             f"  {'(fresh kernel)':<28}{mib(mem['baseline'].get('rss_mib')):>10}"
             f"{mib(mem['baseline'].get('peak_mib')):>10}{'':>8}"]
    for row in mem["after"]:
        err = f"  ERROR {row['error']}" if row["error"] else ""
        lines.append(f"  {row['notebook']:<28}{mib(row['rss_mib']):>10}"
                     f"{mib(row['peak_mib']):>10}{row['seconds']:>8.1f}{err}")
    lines.append(f"  {'end':<28}{mib(mem['final'].get('rss_mib')):>10}"
                 f"{mib(mem['final'].get('peak_mib')):>10}")
    return "\n".join(lines)


def format_machine(info: dict) -> str:
    """The machine of :func:`machine_info` as text."""
    versions = ", ".join(f"{k} {info[k]}" for k in ("numpy", "scipy", "control", "beamlab"))
    blas = info.get("blas") or {}
    blas_text = ", ".join(f"{k} {v.get('name')} {v.get('version')}" for k, v in blas.items())
    env = ", ".join(f"{k}={v}" for k, v in info["env"].items()) or "none set"
    return "\n".join([
        f"machine: {info['platform']}",
        f"cpu: {info['cpu']} ({info['cores']} logical cores, {info['cores_usable']} usable)",
        f"python {info['python']}; {versions}",
        f"blas: {blas_text or 'unknown'}",
        f"BLAS env: {env}",
    ])


def main(argv=None) -> int:
    """Command line: print the machine, the scaling table and the chapter memory."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--quick", action="store_true",
                        help="3 timed runs minimum and a short fill time (rougher numbers)")
    parser.add_argument("--skip-memory", action="store_true",
                        help="do not run the notebooks for the memory figure")
    args = parser.parse_args(argv)
    repeats, fill = (3, 0.1) if args.quick else (7, 0.5)
    out = {"machine": machine_info(), "scaling": run_scaling(repeats, min_total_s=fill)}
    if not args.skip_memory:
        out["memory"] = chapter_memory()
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(format_machine(out["machine"]))
        print()
        print(format_scaling(out["scaling"]))
        if "memory" in out:
            print()
            print(format_memory(out["memory"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Fidelity to the thesis and the reproduction ledger (``python -m beamlab.reproduce``).

Published numbers are read from data/published/*.csv through beamlab.published; none is
typed into a test.
"""
from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest

import beamlab
from beamlab import modes, published, reproduce
from beamlab.params import DataFileError

ID_PATTERN = re.compile(r"^[a-z][a-z0-9_]*(\.[a-z0-9_]+)+$")


# --- Table 3.1 from the parameters ----------------------------------------------------------

@pytest.fixture(scope="module")
def table3_1():
    return published.load("hughes1992_table3_1")


def test_table_3_1_calculated_frequencies(hughes, table3_1):
    """All nine calculated f_i of Table 3.1 follow from the parameters to ±0.01 Hz."""
    printed = np.array([table3_1.value("mode", i, "f_calc_hz") for i in range(1, 10)])
    np.testing.assert_allclose(modes(hughes, 9).freq_hz[1:], printed, rtol=0, atol=0.01)


def test_table_3_1_input_gains(hughes, table3_1):
    """Table 3.1's b_i (modes 0–9, a_i = 1) follow from the parameters to ±0.5 %."""
    printed = np.array([table3_1.value("mode", i, "b") for i in range(10)])
    np.testing.assert_allclose(modes(hughes, 9).input_gain, printed, rtol=5e-3, atol=0)


def _eq_3_75(table3_1, i, column):
    """tau = 1/(zeta omega) from the printed zeta_i and f_i, and the printed rounding."""
    zt, ft, tt = (table3_1.text("mode", i, c) for c in ("zeta", column, "tau_s"))
    tau = 1 / (float(zt) * 2 * np.pi * float(ft))
    tol = published.half_unit(tt) + tau * (published.half_unit(zt) / float(zt)
                                           + published.half_unit(ft) / float(ft))
    return tau, abs(tau - float(tt)) <= tol


def test_table_3_1_tau_rows_try_both_frequencies(table3_1):
    """Eq. 3.75 with the measured and with the calculated f_i: a row that holds with the
    measured frequency is a prediction; one that holds only with the calculated is a reading
    (its computed value the calculated-frequency tau, both numbers in the note); one that
    holds with neither would be not_reproducible. Modes 3-5 hold only with the calculated
    frequency; with it every mode holds."""
    by_id = {r.id: r for r in reproduce.ledger() if r.id.startswith("hughes1992.table3_1.tau")}
    readings = set()
    for i in range(1, 7):
        r = by_id[f"hughes1992.table3_1.tau_s.{i}"]
        (tau_m, ok_m), (tau_c, ok_c) = (_eq_3_75(table3_1, i, c)
                                        for c in ("f_meas_hz", "f_calc_hz"))
        assert ok_c, i
        assert r.ok and r.expected == "match"
        if ok_m:
            assert r.kind == "prediction" and r.computed == pytest.approx(tau_m, rel=1e-12)
        else:
            readings.add(i)
            assert r.kind == "reading" and r.computed == pytest.approx(tau_c, rel=1e-12)
            assert f"{tau_m:.4f}" in r.note and f"{tau_c:.4f}" in r.note
            assert "calculated" in r.note and "measured" in r.note
    assert readings == {3, 4, 5}
    with pytest.raises(ValueError, match="frequency = 'dwell'"):
        reproduce.tau_from_zeta(table3_1, 3, "dwell")


def test_table_a2_rows(hughes):
    """Table A.2: the area, rho and I are the literal products of Table A.1 and no reading
    tried gives them (the depths each needs are disjoint); the mass is the mass of one metre,
    the literal w h l density being 10 % above it."""
    a2 = published.load("hughes1992_table_a2")
    by_id = {r.id: r for r in reproduce.ledger() if r.id.startswith("hughes1992.table_a2.")}
    w, h, rho = hughes.thickness, hughes.depth, hughes.density
    literal = {"area": w * h, "mass_per_length": rho * w * h, "area_moment": h * w**3 / 12}
    readings = reproduce.table_a2_readings()
    for key, value in literal.items():
        r = by_id[f"hughes1992.table_a2.{key}"]
        assert r.kind == "not_reproducible" and r.expected == "mismatch" and not r.ok
        assert r.computed == pytest.approx(value, rel=1e-12)
        half = published.half_unit(a2.text("quantity", key, "value"))
        tried = {k: v for k, v in readings[key].items() if not k.startswith("needs")}
        assert len(tried) >= 4
        assert all(abs(v - r.published) > half for v in tried.values()), key
        assert "tried" in r.note.lower()
    intervals = reproduce.table_a2_depth_intervals()
    assert max(a for a, _ in intervals.values()) > min(b for _, b in intervals.values())
    for (a, b) in intervals.values():
        assert round(a, 3) == round(b, 3) == h
    m = by_id["hughes1992.table_a2.mass"]
    assert m.kind == "reading" and m.ok and m.computed == pytest.approx(rho * w * h * 1.0)
    assert rho * w * h * hughes.length > 1.05 * m.published
    assert "read" in m.note


# --- the ledger -----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def rows():
    return reproduce.ledger()


def test_every_verdict_is_as_declared(rows):
    """Each row reproduces (ok) exactly when it is declared 'match'; mismatches carry a note."""
    unexpected = [(r.id, r.published, r.computed) for r in rows
                  if r.ok != (r.expected == "match")]
    assert unexpected == []
    for r in rows:
        assert r.expected in ("match", "mismatch")
        assert r.tolerance_kind in ("abs", "rel", "below") and r.tolerance > 0
        if r.expected == "mismatch":
            assert r.note, r.id


def test_ids_are_unique_and_dotted_lower_case(rows):
    """Row ids are unique, dotted and lower case (stable handles for the notebooks)."""
    ids = [r.id for r in rows]
    assert len(ids) == len(set(ids))
    bad = [i for i in ids if not ID_PATTERN.match(i)]
    assert bad == []


def test_ledger_covers_table_3_1(rows):
    """The ledger has a row for each of Table 3.1's nine frequencies and ten b_i."""
    ids = {r.id for r in rows}
    assert {f"hughes1992.table3_1.f_calc_hz.{i}" for i in range(1, 10)} <= ids
    assert {f"hughes1992.table3_1.b.{i}" for i in range(10)} <= ids


def test_rows_name_their_source(rows):
    """Every row's source names the seed file it comes from."""
    assert all(".txt" in r.source for r in rows)


def test_json_output(rows, root_dir):
    """`python -m beamlab.reproduce --json` prints a list of rows with the documented keys."""
    out = subprocess.run([sys.executable, "-m", "beamlab.reproduce", "--json"], cwd=root_dir,
                         capture_output=True, text=True, timeout=60, check=True).stdout
    data = json.loads(out)
    assert isinstance(data, list) and len(data) == len(rows)
    for obj in data:
        assert {"id", "source", "published", "computed", "tolerance", "ok"} <= set(obj)
        assert isinstance(obj["ok"], bool)
    assert [obj["id"] for obj in data] == [r.id for r in rows]


def test_text_output_lists_every_id(rows, capsys):
    """The text form of the ledger contains every row id and no 'unexpected' verdict."""
    assert reproduce.main([]) == 0
    text = capsys.readouterr().out
    for r in rows:
        assert r.id in text
    assert "(unexpected!)" not in text
    assert "0 unexpected" in text


def test_only_filter(capsys):
    """--only keeps the rows whose id starts with the prefix."""
    reproduce.main(["--json", "--only", "hughes1992.table1_1."])
    data = json.loads(capsys.readouterr().out)
    assert data and all(d["id"].startswith("hughes1992.table1_1.") for d in data)


def test_row_verdict_arithmetic():
    """Row.ok applies an absolute or a relative tolerance as declared."""
    r = reproduce.Row("x.a", "s.txt", "q", "Hz", 2.0, 2.009, 0.01)
    assert r.ok and r.deviation == pytest.approx(0.009)
    assert not reproduce.Row("x.b", "s.txt", "q", "Hz", 2.0, 2.02, 0.01).ok
    assert reproduce.Row("x.c", "s.txt", "q", "1", 200.0, 200.9, 0.005, "rel").ok
    assert not reproduce.Row("x.d", "s.txt", "q", "1", 200.0, 202.0, 0.005, "rel").ok
    assert reproduce.Row("x.e", "s.txt", "q", "1", 1.0, 2.0, 0.1, expected="mismatch").as_expected
    # "below": a claim without a number ("less than PD"), with a margin.
    assert reproduce.Row("x.f", "s.txt", "q", "1", 1.0, 0.85, 0.1, "below").ok
    assert not reproduce.Row("x.g", "s.txt", "q", "1", 1.0, 0.95, 0.1, "below").ok
    assert reproduce.Row("x.h", "s.txt", "q", "1", 1.0, 0.5, 0.1, "below").tolerance_text() == "≤ 0.9 1"


# --- published tables: loader and malformed files -------------------------------------------

def test_published_values_and_half_unit(table3_1):
    """Values come back as printed strings and floats; blanks are None; half_unit is rounding."""
    assert table3_1.text("mode", 3, "f_meas_hz") == "17.8"
    assert table3_1.value("mode", 7, "zeta") is None
    assert published.half_unit("2.83") == pytest.approx(0.005)
    assert published.half_unit("5.041e3") == pytest.approx(0.5)
    with pytest.raises(KeyError):
        table3_1.value("mode", 3, "no_such_column")
    with pytest.raises(KeyError):
        table3_1.value("mode", 42, "b")


HEADER = "# Test table (seed 000_test.txt, Table 9.9).\n"
MALFORMED_CSV = {
    "no_source_comment": ("mode,f\n1,2.5\n", "source"),
    "no_header_row": (HEADER, "header"),
    "ragged_row": (HEADER + "mode,f,g\n1,2.5\n", "row 1"),
    "non_numeric_cell": (HEADER + "mode,f\n1,2.5\n2,fast\n", "'f'"),
    "infinite_cell": (HEADER + "mode,f\n1,inf\n", "'f'"),
    "nan_cell": (HEADER + "mode,f\n1,nan\n", "'f'"),
}


@pytest.mark.parametrize("case", list(MALFORMED_CSV))
def test_malformed_published_csv(published_dir, case):
    """A malformed published-results CSV raises DataFileError naming the file and problem."""
    text, word = MALFORMED_CSV[case]
    (published_dir / f"bad_{case}.csv").write_text(text, encoding="utf-8")
    with pytest.raises(DataFileError) as info:
        published.load(f"bad_{case}")
    assert f"bad_{case}.csv" in str(info.value) and word in str(info.value)


def test_missing_published_csv(published_dir):
    """A missing published-results file is a DataFileError naming it."""
    with pytest.raises(DataFileError, match="absent_table.csv"):
        published.load("absent_table")


def test_valid_published_csv_with_text_key_and_note(published_dir):
    """Text keys and a 'note' column are allowed; blanks read as None."""
    (published_dir / "good.csv").write_text(
        HEADER + "material,e,note\nsteel,1.9e11,a note\nbrass,,\n", encoding="utf-8")
    t = published.load("good")
    assert t.value("material", "steel", "e") == pytest.approx(1.9e11)
    assert t.value("material", "brass", "e") is None
    assert "000_test.txt" in t.comment


def test_declared_text_columns(published_dir):
    """Columns named in text_columns may hold text; others still must be numbers; an unknown
    text column is an error naming it."""
    (published_dir / "tf.csv").write_text(
        HEADER + "equation,kind,a\n50,real,2\n50,complex,0.1\n", encoding="utf-8")
    t = published.load("tf", ("kind",))
    assert [r["kind"] for r in t.rows] == ["real", "complex"]
    assert t.value("kind", "real", "a") == 2.0
    with pytest.raises(DataFileError, match="'kind'"):
        published.load("tf")
    with pytest.raises(DataFileError, match="no column 'shape'"):
        published.load("tf", ("shape",))


# --- row kinds (issue 10) -------------------------------------------------------------------

def test_every_row_has_a_known_kind(rows):
    assert {r.kind for r in rows} <= set(reproduce.KINDS)
    counts = reproduce.kind_counts(rows)
    assert list(counts) == list(reproduce.KINDS) and sum(counts.values()) == len(rows)


def test_rows_an_inference_was_made_from_are_fitted(rows):
    """A row holding a number that a parameter was inferred from is ``fitted`` (it matches by
    construction), never a ``prediction``; every ``fitted`` row names such a parameter, and
    that parameter is recorded as inferred in its testbed's data file."""
    by_id = {r.id: r for r in rows}
    for param, sources in reproduce.INFERRED_FROM.items():
        name, field = param.split(".", 1)
        p = beamlab.testbed(name)
        assert field in p.inferred or (field in p.other and p.other[field].inferred), param
        for rid in sources:
            assert rid in by_id, (param, rid)
            r = by_id[rid]
            assert r.kind == "fitted", rid
            assert param in reproduce.INFERRED_FROM and rid in reproduce.INFERRED_FROM[r.fitted_to]
    for r in rows:
        if r.kind == "fitted":
            assert r.fitted_to in reproduce.INFERRED_FROM, r.id


def test_rows_of_each_kind_say_what_they_rest_on(rows):
    for r in rows:
        if r.kind in ("reading", "not_reproducible", "undetermined", "fitted", "self_test"):
            assert r.note, r.id
        if r.kind == "not_reproducible":
            assert r.expected == "mismatch"
            assert "tried" in r.note.lower(), r.id
        if r.kind == "reading":
            assert "read" in r.note.lower(), r.id


def test_text_output_ends_with_counts_per_kind(rows, capsys):
    reproduce.main([])
    tail = capsys.readouterr().out.rstrip().splitlines()[-len(reproduce.KINDS):]
    counts = reproduce.kind_counts(rows)
    assert [line.split() for line in tail] == [[k, str(n)] for k, n in counts.items()]


def test_json_rows_carry_their_kind(capsys):
    reproduce.main(["--json", "--only", "hughes1992.table1_1."])
    data = json.loads(capsys.readouterr().out)
    assert data and all(d["kind"] in reproduce.KINDS for d in data)


def test_undetermined_row_holds_when_the_published_value_is_in_the_range():
    Row = reproduce.Row
    r = Row("x.u", "s.txt", "q", "%", 35.0, 34.4, 1.0, kind="undetermined",
            range_computed=(3.0, 53.0), note="observer unprinted")
    assert r.ok and r.verdict == "in range"
    out = Row("x.v", "s.txt", "q", "%", 80.0, 34.4, 1.0, kind="undetermined",
              range_computed=(3.0, 53.0), note="observer unprinted", expected="mismatch")
    assert not out.ok and out.as_expected and out.verdict == "OUT OF RANGE"
    with pytest.raises(ValueError, match="range_computed"):
        Row("x.w", "s.txt", "q", "%", 35.0, 34.4, 1.0, kind="undetermined")
    with pytest.raises(ValueError, match="outside"):
        Row("x.x", "s.txt", "q", "%", 35.0, 60.0, 1.0, kind="undetermined", range_computed=(3, 53))
    with pytest.raises(ValueError, match="kind"):
        Row("x.y", "s.txt", "q", "%", 35.0, 34.4, 1.0, kind="match")
    with pytest.raises(ValueError, match="fitted_to"):
        Row("x.z", "s.txt", "q", "%", 35.0, 34.4, 1.0, kind="fitted")


def test_a_mismatch_is_declared_only_after_the_readings(rows):
    """No row is simply a failed prediction: a printed number that does not follow is either
    ``not_reproducible`` (the readings tried are in its note) or ``undetermined`` and outside
    the range over the unprinted choices."""
    wrong = [(r.id, r.kind) for r in rows
             if r.expected == "mismatch" and r.kind not in ("not_reproducible", "undetermined")]
    assert wrong == []
    assert all(not r.ok for r in rows if r.kind == "undetermined" and r.expected == "mismatch")


def test_readme_quotes_the_ledgers_counts_per_kind(rows, root_dir):
    """The README's table of rows per kind is the ledger's own count (not a stale copy)."""
    text = (root_dir / "README.md").read_text(encoding="utf-8")
    quoted = dict(re.findall(r"^\| (\w+) \| (\d+) \|", text, re.M))
    assert {k: int(quoted[k]) for k in reproduce.KINDS if k in quoted} == reproduce.kind_counts(rows)

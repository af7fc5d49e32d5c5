"""beamlab.warmup: running the chapters once, headless, stores their slow results; a filled
cache or a running warm-up makes ``--if-cold`` do nothing; a failing chapter leaves no marker."""
from __future__ import annotations

import os
import subprocess
import sys

import nbformat
import pytest

from beamlab import cache, warmup


def _notebook(path, *sources):
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s) for s in sources])
    nbformat.write(nb, path)
    return path


@pytest.fixture
def folder(tmp_path, monkeypatch):
    monkeypatch.setenv("BEAMLAB_CACHE_DIR", str(tmp_path / "cache"))
    yield cache.cache_folder()
    monkeypatch.undo()
    cache.cache_folder()


def test_a_warmup_stores_what_a_chapter_computes_and_says_it_is_warm(folder, tmp_path):
    nb = _notebook(tmp_path / "ch.ipynb", "import beamlab\nfrom beamlab import pzt_paper",
                   "p = beamlab.testbed('rpi_pzt1994')\n"
                   "r = pzt_paper.slew(p, 'none', use_pzt=False)")
    assert not warmup.is_warm()
    assert warmup.main(["--if-cold", str(nb)]) == 0
    assert warmup.is_warm()
    assert len(list((folder / "beamlab.pzt_paper.slew").glob("*.pkl"))) == 1
    assert "ch.ipynb" in (folder / "warmup.log").read_text()
    assert not (folder / warmup.LOCK).exists()
    # filled: --if-cold runs nothing (a notebook that would fail is not even opened)
    bad = _notebook(tmp_path / "bad.ipynb", "raise RuntimeError('never run')")
    assert warmup.main(["--if-cold", str(bad)]) == 0


def test_a_failing_chapter_is_logged_and_leaves_no_marker(folder, tmp_path):
    bad = _notebook(tmp_path / "bad.ipynb", "raise RuntimeError('broken chapter')")
    good = _notebook(tmp_path / "good.ipynb", "x = 1")
    assert warmup.main([str(bad), str(good)]) == 1
    assert not warmup.is_warm()
    log = (folder / "warmup.log").read_text()
    assert "bad.ipynb: error" in log and "broken chapter" in log and "good.ipynb: " in log


def test_a_running_warmup_is_not_doubled(folder, tmp_path):
    nb = _notebook(tmp_path / "ch.ipynb", "x = 1")
    (folder / warmup.LOCK).write_text(f"{os.getppid()}\n")     # a process that exists
    assert warmup.main(["--if-cold", str(nb)]) == 0      # another one is running: nothing
    assert not warmup.is_warm()
    assert warmup.main([str(nb)]) == 1                   # asked explicitly: says so


def test_a_killed_warmups_lock_is_taken_over(folder, tmp_path):
    nb = _notebook(tmp_path / "ch.ipynb", "x = 1")
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (folder / warmup.LOCK).write_text(f"{dead.pid}\n")
    assert warmup.main(["--if-cold", str(nb)]) == 0
    assert warmup.is_warm() and not (folder / warmup.LOCK).exists()


def test_off_and_missing_notebooks(tmp_path, monkeypatch):
    monkeypatch.setenv("BEAMLAB_CACHE_DIR", "off")
    assert warmup.main([str(tmp_path / "none.ipynb")]) == 2
    assert warmup.is_warm() is False
    monkeypatch.setenv("BEAMLAB_CACHE_DIR", str(tmp_path / "c"))
    with pytest.raises(FileNotFoundError, match="none.ipynb"):
        warmup.warm([tmp_path / "none.ipynb"])
    monkeypatch.undo()
    cache.cache_folder()

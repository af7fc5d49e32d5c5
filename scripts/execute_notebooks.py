"""Execute chapter notebooks in place, as they are committed (outputs and figures saved).

    .venv/bin/python scripts/execute_notebooks.py notebooks/05_hub_pd_root_locus.ipynb [...]

Runs each notebook top to bottom in a kernel of this Python with the inline matplotlib
backend, one BLAS thread and a throwaway home (as the tests do), and writes it back only if
every cell ran without error. Outputs are deterministic (seeded randomness, fixed formats), so
re-executing an unchanged chapter changes only execution counts and widget ids.
"""
from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

import nbformat
from nbclient import NotebookClient


def execute(path: Path) -> None:
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(nb, timeout=900, kernel_name="python3",
                            resources={"metadata": {"path": str(path.parent)}})
    client.execute()
    nbformat.write(nb, path)


def main(argv: list[str]) -> int:
    if not argv:
        print(__doc__)
        return 2
    with tempfile.TemporaryDirectory() as home:
        os.environ.update(HOME=home, IPYTHONDIR=f"{home}/ipython", MPLCONFIGDIR=f"{home}/mpl",
                          MPLBACKEND="module://matplotlib_inline.backend_inline",
                          PYTHONDONTWRITEBYTECODE="1")
        os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
        for name in argv:
            print(f"executing {name} ...", flush=True)
            execute(Path(name))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))

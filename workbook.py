#!/usr/bin/env python3
"""Set up, open and test the beamlab workbook.

Needs only Python 3.11 or newer; everything else is installed into a virtual
environment, ``.venv/`` beside this file, the first time a command needs it.

    python3 workbook.py open [--student] [--no-browser] [--port N] [--no-warmup]
        Create or update .venv, then start JupyterLab on notebooks/00_index.ipynb
        (the instructor's edition). With --student, first make or update the student
        edition in student/ (as `workbook.py student` does: a notebook you edited there
        is left alone, and named), then start JupyterLab on student/00_index.ipynb.
        The server listens on 127.0.0.1 only and asks for a random token, which
        is part of the URL printed (and opened in the browser unless --no-browser).
        Stop it with Ctrl-C. Unless --no-warmup, the first open of a new version also
        runs every chapter once in the background, at the lowest priority, so that
        their slow computations are stored (beamlab.cache, beamlab.warmup) before the
        student reaches them.

    python3 workbook.py test [pytest arguments...]
        Create or update .venv, then run pytest on tests/ and, under nbval
        (--nbval-lax), on every notebook in notebooks/. Jupyter, IPython and
        matplotlib use a temporary home. Exits with pytest's exit code; collecting
        no test at all (pytest's code 5) is a failure. Without arguments the browser
        test runs as a second, concurrent pytest process (its report follows).

    python3 workbook.py student [--backup]
        Create or update .venv, then make the student edition (worked solutions
        removed, model answers folded) in student/ with `python -m beamlab.student`.
        A notebook you edited there is never overwritten: it is refused, or with
        --backup kept as a .bak file.

The environment is reinstalled only when environment.txt or pyproject.toml have
changed since the last successful install (a hash is kept in .venv).
"""
import sys

MIN_PYTHON = (3, 11)

if sys.version_info < MIN_PYTHON:
    sys.exit(
        "workbook.py needs Python %d.%d or newer; this is Python %s (%s).\n"
        "Install a newer Python and run it as, e.g., python3.11 workbook.py ..."
        % (MIN_PYTHON + (sys.version.split()[0], sys.executable))
    )

import argparse
import ast
import hashlib
import json
import os
import re
import secrets
import shutil
import socket
import subprocess
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"
REQUIREMENTS = ROOT / "environment.txt"
PYPROJECT = ROOT / "pyproject.toml"
NOTEBOOKS = ROOT / "notebooks"
STUDENT = ROOT / "student"
INDEX_NOTEBOOK = "00_index.ipynb"
SANITIZE_CFG = ROOT / "tests" / "nbval_sanitize.cfg"
LABSERVER = ROOT / "beamlab" / "labserver.py"
STAMP = VENV / "beamlab-install.sha256"

# JupyterLab settings: no "be notified about news?" prompt, no update check; notebooks drawn
# whole ("windowingMode": "none"). JupyterLab's default windowing (content-visibility) rewrote
# every cell's style on every frame for 20 s and more after chapter 6 was first run here,
# holding the page's main thread 70 % busy, which made every slider of the chapter slow; the
# chapters have about fifty cells, which JupyterLab draws whole without trouble.
LAB_OVERRIDES = {
    "@jupyterlab/apputils-extension:notification": {
        "fetchNews": "false",
        "checkForUpdates": False,
    },
    "@jupyterlab/notebook-extension:tracker": {"windowingMode": "none"},
}

# Backend of the notebook kernels under test: the one JupyterLab uses, so that
# static figures are inline PNGs. The pytest process itself uses Agg.
KERNEL_MPLBACKEND = "module://matplotlib_inline.backend_inline"
PYTEST_NO_TESTS_COLLECTED = 5


# ----------------------------------------------------------------- helpers


def say(message):
    """Print a progress message of this script (not of the tools it runs)."""
    print("[workbook] " + message, flush=True)


def venv_bin(name):
    """Path of an executable inside .venv."""
    if os.name == "nt":
        return VENV / "Scripts" / (name + ".exe")
    return VENV / "bin" / name


def run(cmd, **kwargs):
    """Run a command, stopping this script with a clear message if it fails."""
    result = subprocess.run([str(c) for c in cmd], **kwargs)
    if result.returncode != 0:
        sys.exit("[workbook] failed (exit code %d): %s" % (result.returncode, " ".join(map(str, cmd))))
    return result


def is_root():
    """True when running as root (JupyterLab then needs --allow-root)."""
    return hasattr(os, "geteuid") and os.geteuid() == 0


# ------------------------------------------------------------- environment


def install_hash():
    """Hash of the files that define the environment (and of this Python's version)."""
    digest = hashlib.sha256()
    digest.update(("python %d.%d\n" % sys.version_info[:2]).encode())
    for path in (REQUIREMENTS, PYPROJECT):
        digest.update(path.name.encode() + b"\n" + path.read_bytes())
    return digest.hexdigest()


def venv_works():
    """True when .venv has a Python that runs."""
    python = venv_bin("python")
    if not python.exists():
        return False
    return subprocess.run([str(python), "-c", "pass"]).returncode == 0


def create_venv():
    """Create .venv from scratch (a broken one is replaced)."""
    if VENV.exists():
        say("replacing the broken environment in %s" % VENV)
        shutil.rmtree(VENV)
    say("creating the Python environment in %s" % VENV)
    result = subprocess.run([sys.executable, "-m", "venv", str(VENV)])
    if result.returncode != 0 or not venv_works():
        shutil.rmtree(VENV, ignore_errors=True)
        sys.exit(
            "[workbook] could not create %s with %s -m venv.\n"
            "On Debian or Ubuntu, `apt-get install python3-venv` provides what is missing."
            % (VENV, sys.executable)
        )


def install_packages():
    """pip install environment.txt and the beamlab package (editable) into .venv."""
    say("installing packages from %s and beamlab (editable); the first time takes a minute or two"
        % REQUIREMENTS.name)
    run([venv_bin("python"), "-m", "pip", "install", "--disable-pip-version-check",
         "-r", REQUIREMENTS, "-e", ROOT], cwd=ROOT)


def write_lab_overrides():
    """Turn off JupyterLab's news and update notifications for this environment."""
    settings = VENV / "share" / "jupyter" / "lab" / "settings"
    settings.mkdir(parents=True, exist_ok=True)
    path = settings / "overrides.json"
    overrides = {}
    if path.exists():
        try:
            overrides = json.loads(path.read_text(encoding="utf-8"))
        except ValueError:
            overrides = {}
    overrides.update(LAB_OVERRIDES)
    path.write_text(json.dumps(overrides, indent=2) + "\n", encoding="utf-8")


def ensure_environment():
    """Create .venv if needed and (re)install packages if their definition changed."""
    if not venv_works():
        create_venv()
    wanted = install_hash()
    installed = STAMP.read_text().strip() if STAMP.exists() else None
    if installed == wanted:
        say("environment up to date (%s)" % VENV)
    else:
        STAMP.unlink(missing_ok=True)
        install_packages()
        STAMP.write_text(wanted + "\n")
    write_lab_overrides()


# -------------------------------------------------------------------- open


def free_port(first, tries=50):
    """The first port from `first` on that can be bound on 127.0.0.1."""
    for port in range(first, first + tries):
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
            try:
                sock.bind(("127.0.0.1", port))
            except OSError:
                continue
            return port
    sys.exit("[workbook] no free port in %d-%d on 127.0.0.1; try --port" % (first, first + tries - 1))


def labserver_arg():
    """The JupyterLab option selecting beamlab.labserver.NoDelayConnection: the string
    ``SERVER_ARG`` of beamlab/labserver.py, read from its text (this script runs before the
    environment that can import beamlab exists)."""
    tree = ast.parse(LABSERVER.read_text(encoding="utf-8"))
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "SERVER_ARG"
                                                for t in node.targets):
            return ast.literal_eval(node.value)
    sys.exit("[workbook] %s defines no SERVER_ARG" % LABSERVER)


def lab_command(port, no_browser, folder=None):
    """The JupyterLab command line on `folder` (default notebooks/; the token is passed in
    the environment)."""
    folder = NOTEBOOKS if folder is None else folder
    cmd = [
        str(venv_bin("jupyter")), "lab",
        "--ServerApp.ip=127.0.0.1",
        "--ServerApp.port=%d" % port,
        "--ServerApp.port_retries=0",
        "--ServerApp.root_dir=%s" % folder,
        "--LabApp.default_url=/lab/tree/%s" % INDEX_NOTEBOOK,
        # TCP_NODELAY on kernel websockets: ~35 ms less per widget round trip
        # (see beamlab/labserver.py).
        labserver_arg(),
    ]
    if no_browser:
        cmd.append("--no-browser")
    if is_root():
        cmd.append("--allow-root")
    return cmd


def cmd_open(args):
    """Start JupyterLab on the index notebook, on 127.0.0.1 with a token.

    With ``--student``, the student edition is made or updated first (never overwriting a
    notebook the student edited: those are named and left as they are) and JupyterLab starts
    on ``student/``.
    """
    ensure_environment()
    folder = NOTEBOOKS
    if args.student:
        code, kept = build_student_edition()
        if code != 0 and not (code == 1 and kept):   # 1 with no notebook named: a crash
            sys.exit("[workbook] the student edition could not be made (exit code %d); "
                     "see the message above" % code)
        if kept:
            say("left alone, because you edited them since they were made: %s. They keep "
                "your work but not the instructor's latest changes; `python3 workbook.py "
                "student --backup` keeps them as .bak files and writes fresh copies."
                % ", ".join(kept))
        folder = STUDENT
    if not (folder / INDEX_NOTEBOOK).exists():
        say("warning: %s does not exist yet" % (folder / INDEX_NOTEBOOK))
    port = free_port(args.port)
    token = secrets.token_urlsafe(32)
    env = dict(os.environ, JUPYTER_TOKEN=token, JUPYTER_PLATFORM_DIRS="1")
    # The workbook's matrices are small (at most ~100 x 100): one BLAS thread answers a
    # slider faster than two that spin against the browser for the same two cores.
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    url = "http://127.0.0.1:%d/lab/tree/%s?token=%s" % (port, INDEX_NOTEBOOK, token)
    edition = "the student edition" if args.student else "the instructor's edition"
    say("starting JupyterLab on %s (%s) at 127.0.0.1:%d (stop it with Ctrl-C). Open:"
        % (edition, folder, port))
    print("\n    %s\n" % url, flush=True)
    if not args.no_warmup:
        start_warmup(env)
    launch(lab_command(port, args.no_browser, folder), env, folder)


def warmup_command():
    """`python -m beamlab.warmup --if-cold` on every chapter of the instructor's edition."""
    chapters = sorted(p for p in NOTEBOOKS.glob("[0-9][0-9]*.ipynb")
                      if p.name != INDEX_NOTEBOOK)
    return [str(venv_bin("python")), "-m", "beamlab.warmup", "--if-cold",
            *[str(p) for p in chapters]]


def start_warmup(env):
    """Fill the persistent cache in the background, at the lowest priority (beamlab.warmup):
    it does nothing when the cache is already filled, and it outlives this launcher."""
    env = {k: v for k, v in env.items() if k != "JUPYTER_TOKEN"}
    kwargs = dict(env=env, cwd=NOTEBOOKS, stdin=subprocess.DEVNULL,
                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if os.name == "nt":
        kwargs["creationflags"] = getattr(subprocess, "IDLE_PRIORITY_CLASS", 0)
    else:
        kwargs["start_new_session"] = True
        kwargs["preexec_fn"] = lambda: os.nice(19)
    try:
        subprocess.Popen(warmup_command(), **kwargs)
    except OSError as err:
        say("note: the background warm-up of the cache did not start (%s); chapters "
            "compute on their first opening instead" % err)


def launch(cmd, env, folder):
    """Replace this process by JupyterLab (`cmd`) running in `folder` (on Windows: run it and
    exit with its exit code)."""
    if os.name == "nt":
        sys.exit(subprocess.run(cmd, env=env, cwd=folder).returncode)
    os.chdir(folder)
    os.execve(cmd[0], cmd, env)


# -------------------------------------------------------------------- test


def write_test_kernelspec(jupyter_path):
    """A `python3` kernel of .venv's Python with the inline matplotlib backend.

    It goes into JUPYTER_PATH, which Jupyter searches before the venv's own
    share/jupyter (a kernelspec in JUPYTER_DATA_DIR would come after it).
    """
    kernel_dir = Path(jupyter_path) / "kernels" / "python3"
    kernel_dir.mkdir(parents=True)
    spec = {
        "argv": [str(venv_bin("python")), "-Xfrozen_modules=off", "-m", "ipykernel_launcher",
                 "-f", "{connection_file}"],
        "display_name": "Python 3 (beamlab tests)",
        "language": "python",
        "env": {"MPLBACKEND": KERNEL_MPLBACKEND},
    }
    (kernel_dir / "kernel.json").write_text(json.dumps(spec, indent=2), encoding="utf-8")


def test_environment(home):
    """Environment variables for pytest: a throwaway home for Jupyter, IPython, matplotlib."""
    home = Path(home)
    env = dict(os.environ)
    env.update(
        HOME=str(home),
        JUPYTER_CONFIG_DIR=str(home / "jupyter-config"),
        JUPYTER_DATA_DIR=str(home / "jupyter-data"),
        JUPYTER_PATH=str(home / "jupyter-path"),
        JUPYTER_RUNTIME_DIR=str(home / "jupyter-runtime"),
        JUPYTER_PLATFORM_DIRS="1",
        IPYTHONDIR=str(home / "ipython"),
        MPLCONFIGDIR=str(home / "matplotlib"),
        MPLBACKEND="Agg",
        PYTHONDONTWRITEBYTECODE="1",
    )
    # As for `open`: one BLAS thread per kernel, so that the suite, its kernels and the
    # browser test do not oversubscribe a small machine's cores.
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    write_test_kernelspec(env["JUPYTER_PATH"])
    return env


def pytest_command(extra_args):
    """pytest on testpaths (tests/, notebooks/) with the notebooks under nbval."""
    return [
        str(venv_bin("python")), "-m", "pytest",
        "--nbval-lax",
        "--nbval-kernel-name=python3",
        "--nbval-sanitize-with", str(SANITIZE_CFG),
        *extra_args,
    ]


BROWSER_TESTS = "tests/test_browser.py"


def cmd_test(pytest_args):
    """Run the unit tests and the notebooks; exit with pytest's exit code.

    With no pytest arguments, the browser test (JupyterLab + Chromium, mostly waiting on the
    browser and the lab's kernels) runs as a second pytest process beside the rest, so the
    two cores of a small machine are both used; its report is printed after the main one.
    The run fails if either fails. With arguments, one pytest runs exactly what was asked.
    """
    ensure_environment()
    if not any(NOTEBOOKS.glob("*.ipynb")):
        say("warning: no notebooks in %s" % NOTEBOOKS)
    with tempfile.TemporaryDirectory(prefix="beamlab-test-home-") as home:
        if pytest_args:
            env = test_environment(home)
            cmd = pytest_command(pytest_args)
            say("running: " + " ".join(cmd))
            codes = [subprocess.run(cmd, env=env, cwd=ROOT).returncode]
        else:
            codes = _run_split(Path(home))
    code = next((c for c in codes if c != 0), 0)
    if code == PYTEST_NO_TESTS_COLLECTED:
        say("FAILED: pytest ran no tests (exit code 5: none collected, or all deselected)")
    elif code != 0:
        say("FAILED: pytest exit code %d" % code)
    sys.exit(code)


def _run_split(home):
    """The main suite and the browser test as two concurrent pytest processes."""
    (home / "main").mkdir()
    (home / "browser").mkdir()
    browser_cmd = pytest_command(["-p", "no:cacheprovider", BROWSER_TESTS])
    main_cmd = pytest_command(["--ignore=" + BROWSER_TESTS])
    log_path = home / "browser.log"
    say("running, in parallel: " + " ".join(browser_cmd) + "  (report below)")
    with open(log_path, "w", encoding="utf-8") as log:
        browser = subprocess.Popen(browser_cmd, env=test_environment(home / "browser"), cwd=ROOT,
                                   stdout=log, stderr=subprocess.STDOUT)
        try:
            say("running: " + " ".join(main_cmd))
            main_code = subprocess.run(main_cmd, env=test_environment(home / "main"),
                                       cwd=ROOT).returncode
            browser_code = browser.wait()
        except BaseException:
            browser.kill()
            raise
    say("browser test (%s):" % BROWSER_TESTS)
    sys.stdout.write(log_path.read_text(encoding="utf-8", errors="replace"))
    sys.stdout.flush()
    if main_code:
        say("main suite: pytest exit code %d" % main_code)
    if browser_code:
        say("browser test: pytest exit code %d" % browser_code)
    return [main_code, browser_code]


# ----------------------------------------------------------------- student


# A line of beamlab.student's report naming a notebook it did not overwrite (BuildReport).
REFUSED_LINE = re.compile(r"^REFUSED to overwrite (\S+?):", re.MULTILINE)


def student_command(backup=False):
    """The command that makes the student edition of notebooks/ in student/."""
    cmd = [str(venv_bin("python")), "-m", "beamlab.student",
           "--source", str(NOTEBOOKS), "--dest", str(STUDENT)]
    if backup:
        cmd.append("--backup")
    return cmd


def build_student_edition():
    """Make or update the student edition (for `open --student`), showing its report.

    Returns beamlab.student's exit code (0 all written or up to date, 1 some refused, 2 bad
    solution markers) and the notebooks it left alone because the student edited them.
    """
    cmd = student_command()
    say("making the student edition: " + " ".join(cmd))
    result = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, text=True)
    sys.stdout.write(result.stdout)
    sys.stdout.flush()
    return result.returncode, REFUSED_LINE.findall(result.stdout)


def cmd_student(args):
    """Make the student edition with beamlab.student, inside .venv."""
    ensure_environment()
    cmd = student_command(args.backup)
    say("running: " + " ".join(cmd))
    sys.exit(subprocess.run(cmd, cwd=ROOT).returncode)


# -------------------------------------------------------------------- main


def parse_args(argv):
    """Parse the command line (see the module docstring)."""
    parser = argparse.ArgumentParser(
        prog="python3 workbook.py",
        description="Set up, open and test the beamlab workbook.",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    open_ = commands.add_parser("open", help="start JupyterLab on the workbook")
    open_.add_argument("--student", action="store_true",
                       help="make or update the student edition in student/ and open it")
    open_.add_argument("--no-browser", action="store_true", help="do not open a browser")
    open_.add_argument("--port", type=int, default=8888,
                       help="first port to try on 127.0.0.1 (default 8888)")
    open_.add_argument("--no-warmup", action="store_true",
                       help="do not fill the cache in the background (beamlab.warmup)")
    open_.set_defaults(func=cmd_open)

    # Listed for the help text only: main() passes everything after `test` to pytest.
    commands.add_parser("test", help="run the tests and the notebooks (nbval); "
                        "further arguments go to pytest")

    student = commands.add_parser("student", help="make the student edition")
    student.add_argument("--backup", action="store_true",
                         help="keep an edited student notebook as a .bak file, then rebuild it")
    student.set_defaults(func=cmd_student)
    return parser.parse_args(argv)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    try:
        if argv[:1] == ["test"]:
            cmd_test(argv[1:])  # pytest's own options must not meet argparse
        else:
            args = parse_args(argv)
            args.func(args)
    except KeyboardInterrupt:
        sys.exit(130)


if __name__ == "__main__":
    main()

"""The JupyterLab option of beamlab.labserver is written once: workbook.py reads it from the
module's text, tests/labdriver.py imports it, and it names the class that exists."""
import importlib.util
from pathlib import Path

from beamlab import labserver

ROOT = Path(__file__).resolve().parents[1]


def _workbook():
    spec = importlib.util.spec_from_file_location("workbook_script", ROOT / "workbook.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)            # defines functions only; main() is not run
    return module


def test_server_arg_names_the_connection_class():
    option, _, target = labserver.SERVER_ARG.partition("=")
    assert option == "--ServerApp.kernel_websocket_connection_class"
    module, _, name = target.rpartition(".")
    assert module == labserver.__name__ and getattr(labserver, name) is labserver.NoDelayConnection


def test_workbook_and_labdriver_pass_the_same_option():
    wb = _workbook()
    assert wb.labserver_arg() == labserver.SERVER_ARG
    assert labserver.SERVER_ARG in wb.lab_command(8888, True)
    import labdriver
    assert labdriver.SERVER_ARG is labserver.SERVER_ARG

"""JupyterLab server setting for fast widgets: TCP_NODELAY on the kernel websockets.

jupyter_server writes each kernel message (``status: busy``, the widget's reply, ``status:
idle``) to the browser as a separate small websocket frame without disabling Nagle's
algorithm, so the second frame waits for the browser's delayed ACK — about 40 ms on Linux.
Measured here on a widget echo in JupyterLab with headless Chromium: 48 ms median round trip
without, 13 ms with TCP_NODELAY. Every slider in the workbook pays this twice otherwise.

It is switched on by the configurable connection class (no patching of jupyter_server):
``--ServerApp.kernel_websocket_connection_class=beamlab.labserver.NoDelayConnection``, the
string :data:`SERVER_ARG`: ``tests/labdriver.py`` (the browser test and benchmark) imports it,
and ``workbook.py open`` reads it from this file's text (it runs before the environment that
can import beamlab exists), so the option is written once.
"""
from __future__ import annotations

from jupyter_server.services.kernels.connection.channels import ZMQChannelsWebsocketConnection

__all__ = ["NoDelayConnection", "SERVER_ARG"]

#: The command-line option that selects this connection class (one string literal: workbook.py
#: reads it with ``ast.literal_eval``).
SERVER_ARG = ("--ServerApp.kernel_websocket_connection_class="
              "beamlab.labserver.NoDelayConnection")


class NoDelayConnection(ZMQChannelsWebsocketConnection):
    """jupyter_server's kernel websocket connection with Nagle's algorithm off."""

    def connect(self):
        """Switch TCP_NODELAY on for this websocket, then connect as jupyter_server does.

        Returns
        -------
        object
            What ``ZMQChannelsWebsocketConnection.connect`` returns (an awaitable).
        """
        self.websocket_handler.set_nodelay(True)
        return super().connect()

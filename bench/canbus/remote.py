"""Run a python-can-remote server on loopback: the cross-process bus of the bench.

The server (``python -m can_remote``) serves one python-can bus to any number of websocket
clients; with ``-i virtual`` every client gets a virtual bus on the same channel inside the
server process, so frames sent by one client reach all the others. Clients open it with the bus
spec ``remote:ws://127.0.0.1:PORT``.
"""

from __future__ import annotations

import logging
import os
import socket
import subprocess
import sys
import tempfile
import time
from types import TracebackType

from bench.errors import BusError

log = logging.getLogger(__name__)


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port that was free a moment ago (the OS picks it)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        port: int = s.getsockname()[1]
        return port


class RemoteServer:
    """A ``python -m can_remote`` subprocess; a context manager that always kills it."""

    def __init__(
        self,
        port: int | None = None,
        host: str = "127.0.0.1",
        interface: str = "virtual",
        channel: str = "crawl-bench-remote",
        start_timeout_s: float = 10.0,
    ) -> None:
        self.host = host
        self.port = port or free_port(host)
        self.interface = interface
        self.channel = channel
        self.start_timeout_s = start_timeout_s
        self._proc: subprocess.Popen[bytes] | None = None
        self._log = tempfile.TemporaryFile()  # noqa: SIM115 (lives as long as the server)

    @property
    def url(self) -> str:
        return f"ws://{self.host}:{self.port}/"

    @property
    def spec(self) -> str:
        return f"remote:{self.url}"

    def start(self) -> RemoteServer:
        cmd = [
            sys.executable,
            "-m",
            "can_remote",
            "-i",
            self.interface,
            "-c",
            self.channel,
            "-H",
            self.host,
            "-p",
            str(self.port),
        ]
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        self._proc = subprocess.Popen(
            cmd, stdin=subprocess.DEVNULL, stdout=self._log, stderr=subprocess.STDOUT, env=env
        )
        deadline = time.monotonic() + self.start_timeout_s
        while time.monotonic() < deadline:
            if self._proc.poll() is not None:
                raise BusError(f"python-can-remote server exited at start:\n{self.output()}")
            try:
                with socket.create_connection((self.host, self.port), timeout=0.2):
                    log.debug("remote server up on %s", self.url)
                    return self
            except OSError:
                time.sleep(0.05)
        self.stop()
        raise BusError(
            f"python-can-remote server did not listen on {self.url} within {self.start_timeout_s} s"
        )

    def output(self) -> str:
        """What the server printed so far (for error reports)."""
        self._log.flush()
        self._log.seek(0)
        return self._log.read().decode(errors="replace")[-4000:]

    def stop(self) -> None:
        """Kill the server (idempotent)."""
        proc, self._proc = self._proc, None
        if proc is None:
            return
        if proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(timeout=3)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(timeout=3)

    def __enter__(self) -> RemoteServer:
        return self.start()

    def __exit__(
        self, et: type[BaseException] | None, ev: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.stop()
        self._log.close()


def start_server(port: int | None = None, **kwargs: object) -> RemoteServer:
    """Start a loopback server and return it (use as a context manager to stop it)."""
    return RemoteServer(port, **kwargs).start()  # type: ignore[arg-type]

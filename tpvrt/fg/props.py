"""A small client for FlightGear's telnet property server (`--telnet=...`): get and set properties.

It switches the connection to FlightGear's `data` mode, where `get PATH` answers the bare value on
one line (no prompt, no quoting). FlightGear only serves the port between frames, and loading
scenery blocks it for minutes on a slow machine: use long timeouts.
"""

from __future__ import annotations

import socket
import time


class PropertyClient:
    def __init__(self, host: str = "127.0.0.1", port: int = 5401, timeout_s: float = 60.0):
        self.sock = socket.create_connection((host, port), timeout=timeout_s)
        self._buf = b""
        self._send("data")

    @classmethod
    def connect_when_up(cls, port: int, deadline_s: float, host: str = "127.0.0.1",
                        timeout_s: float = 60.0, alive=lambda: True) -> PropertyClient:
        """Retry connecting until `deadline_s` (time.monotonic()) while `alive()`; TimeoutError after."""
        while time.monotonic() < deadline_s and alive():
            try:
                return cls(host, port, timeout_s)
            except OSError:
                time.sleep(1.0)
        raise TimeoutError(f"FlightGear's property server on {host}:{port} did not answer in time")

    def _send(self, line: str) -> None:
        self.sock.sendall(line.encode() + b"\r\n")

    def _line(self) -> str:
        while b"\n" not in self._buf:
            chunk = self.sock.recv(4096)
            if not chunk:
                raise ConnectionError("FlightGear closed the property connection")
            self._buf += chunk
        line, self._buf = self._buf.split(b"\n", 1)
        text = line.decode(errors="replace").strip("\r")
        return text.rsplit("/> ", 1)[-1]       # a prompt left over from before `data` mode

    def get(self, path: str) -> str:
        self._send(f"get {path}")
        return self._line()

    def get_many(self, paths) -> list[str]:
        """Several values in one round trip: all requests are sent before reading the answers,
        so FlightGear answers them in the same frame."""
        paths = list(paths)
        self.sock.sendall(b"".join(f"get {p}\r\n".encode() for p in paths))
        return [self._line() for _ in paths]

    def get_float(self, path: str) -> float:
        return float(self.get(path))

    def set(self, path: str, value) -> None:
        self._send(f"set {path} {value}")

    def close(self) -> None:
        try:
            self._send("quit")
        except OSError:
            pass
        self.sock.close()

    def __enter__(self) -> PropertyClient:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

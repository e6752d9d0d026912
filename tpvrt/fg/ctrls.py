"""Receiving what FlightGear sends with `--native-ctrls=socket,out,HZ,HOST,PORT,udp`.

A non-blocking UDP socket bound to 127.0.0.1 unless told otherwise. `poll()` drains every queued
datagram and returns the newest good FGNetCtrls v27 packet; garbage, short, oversized or
wrong-version datagrams are counted and ignored, never raised.
"""

from __future__ import annotations

import socket
from typing import Any

from .packet import CtrlsPacket, PacketError, decode_ctrls

_RECV_BYTES = 65536          # larger than any datagram, so an oversized one is seen whole and rejected


class CtrlsReceiver:
    def __init__(self, port: int, host: str = "127.0.0.1"):
        family = socket.AF_INET6 if ":" in host else socket.AF_INET
        self.sock = socket.socket(family, socket.SOCK_DGRAM)
        self.sock.setblocking(False)
        self.sock.bind((host, port))
        self.address = self.sock.getsockname()[:2]
        self.received = 0
        self.rejected = 0
        self.last_rejection = ""
        self.latest: CtrlsPacket | None = None

    def poll(self) -> CtrlsPacket | None:
        """Read all waiting datagrams; the newest good packet of this poll, or None."""
        newest = None
        while True:
            try:
                data = self.sock.recv(_RECV_BYTES)
            except (BlockingIOError, InterruptedError):
                break
            except OSError as exc:           # e.g. a closed socket: report as nothing received
                self.last_rejection = f"recv: {exc}"
                break
            try:
                newest = decode_ctrls(data)
                self.received += 1
            except PacketError as exc:
                self.rejected += 1
                self.last_rejection = str(exc)
        if newest is not None:
            self.latest = newest
        return newest

    def close(self) -> dict[str, Any]:
        self.sock.close()
        return {"ctrls_received": self.received, "ctrls_rejected": self.rejected}

    def __enter__(self) -> CtrlsReceiver:
        return self

    def __exit__(self, *exc) -> None:
        self.sock.close()

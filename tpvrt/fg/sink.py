"""The FlightGear sink: one FGNetFDM v24 datagram per output frame to every destination.

One unconnected, non-blocking UDP socket per address family sends with `sendto`, so nothing waits
for or depends on FlightGear: an absent or restarting FlightGear costs a counted send error, never
a blocked or failed run. The loop decimates to `rate_hz` (default 60 Hz); each Frame handed to
`write` becomes one packet.
"""

from __future__ import annotations

import ipaddress
import socket
import time
from typing import Any

from ..errors import ConfigError
from .geodesy import LocalFrame
from .packet import AGL_UNKNOWN_M, Sanitiser, encode_frame

DEFAULT_RATE_HZ = 60.0
DEFAULT_PORT = 5502


def parse_address(text: str, source: str = "--fg") -> tuple[str, int]:
    """'HOST:PORT' (or '[IPv6]:PORT', or ':PORT' / 'PORT' for 127.0.0.1) -> (host, port).

    A malformed address is a ConfigError naming `source`, raised before anything starts.
    """
    s = str(text).strip()
    host, sep, port_text = s.rpartition(":")
    if not sep:
        host, port_text = "", s
    if host.startswith("[") and host.endswith("]"):
        host = host[1:-1]
    elif ":" in host:
        raise ConfigError(source, None, None, f"bad address {text!r}: write an IPv6 host in brackets, "
                          "e.g. [::1]:5502")
    host = host or "127.0.0.1"
    if not port_text.isdigit() or not 1 <= int(port_text) <= 65535:
        raise ConfigError(source, None, None, f"bad address {text!r}: expected HOST:PORT with a port "
                          "1..65535, e.g. 127.0.0.1:5502")
    if any(c.isspace() for c in host):
        raise ConfigError(source, None, None, f"bad address {text!r}: the host contains spaces")
    return host, int(port_text)


def resolve_address(host: str, port: int, source: str = "--fg") -> tuple[int, tuple]:
    """(family, sockaddr) for a host name or literal; resolving happens once, at open."""
    try:
        ip = ipaddress.ip_address(host)
        family = socket.AF_INET6 if ip.version == 6 else socket.AF_INET
        return family, (host, port)
    except ValueError:
        pass
    try:
        infos = socket.getaddrinfo(host, port, socket.AF_INET, socket.SOCK_DGRAM)
    except socket.gaierror as exc:
        raise ConfigError(source, None, None, f"cannot resolve host {host!r}: {exc.strerror}") from None
    return infos[0][0], infos[0][4]


class FlightGearSink:
    """Streams Frames to one or more FlightGear instances (`--fdm=null --native-fdm=socket,in,...`).

    figures from close(): destinations, packets_sent, send_errors, frames_dropped (a frame that
    could not be encoded), sanitised_values (NaN/inf/overflow replaced before sending).
    """

    name = "flightgear"

    def __init__(self, destinations, rate_hz: float = DEFAULT_RATE_HZ, source: str = "--fg"):
        if not destinations:
            raise ConfigError(source, None, None, "no FlightGear destination given (HOST:PORT)")
        if not rate_hz > 0:
            raise ConfigError(source, None, None, f"rate must be positive, got {rate_hz}")
        self.rate_hz = float(rate_hz)
        self.addresses = [d if isinstance(d, tuple) else parse_address(d, source) for d in destinations]
        self._targets = [resolve_address(h, p, source) for h, p in self.addresses]
        self._sockets: dict[int, socket.socket] = {}
        self._sends: list[tuple[Any, tuple]] = []
        self._frame: LocalFrame | None = None
        self.sanitiser = Sanitiser()
        self.packets_sent = 0
        self.send_errors = 0
        self.frames_dropped = 0
        self.last_error = ""

    def open(self, info) -> None:
        self._frame = LocalFrame(info.reference)
        for family, addr in self._targets:
            if family not in self._sockets:
                sock = socket.socket(family, socket.SOCK_DGRAM)
                sock.setblocking(False)
                self._sockets[family] = sock
            self._sends.append((self._sockets[family].sendto, addr))

    def write(self, frame) -> None:
        try:
            lat, lon, alt = self._frame.scene_to_geodetic(frame.north_m, frame.east_m, frame.down_m)
            agl = frame.extras.get("agl_m", AGL_UNKNOWN_M) if frame.extras else AGL_UNKNOWN_M
            data = encode_frame(frame, lon, lat, alt, self.sanitiser, int(time.time()), agl)
        except Exception as exc:            # a bad frame must not stop the run: count and go on
            self.frames_dropped += 1
            self.last_error = f"encode: {exc!r}"
            return
        for sendto, addr in self._sends:
            try:
                sendto(data, addr)
                self.packets_sent += 1
            except OSError as exc:          # refused, unreachable, buffer full: FG is not there
                self.send_errors += 1
                self.last_error = f"send to {addr[0]}:{addr[1]}: {exc.strerror or exc}"

    def event(self, time_s: float, text: str) -> None:
        pass

    def close(self) -> dict[str, Any]:
        for sock in self._sockets.values():
            sock.close()
        self._sockets.clear()
        self._sends.clear()
        out = {"destinations": [f"{h}:{p}" for h, p in self.addresses], "rate_hz": self.rate_hz,
               "packets_sent": self.packets_sent, "send_errors": self.send_errors,
               "frames_dropped": self.frames_dropped, "sanitised_values": self.sanitiser.count}
        if self.last_error:
            out["last_error"] = self.last_error
        return out

"""The FlightGear link: native-FDM packets (packet.py), WGS-84 geodesy (geodesy.py), the UDP sink
(sink.py), the ctrls receiver (ctrls.py), fgfs command lines (launch.py), replay and the CLI."""

from .sink import FlightGearSink, parse_address

__all__ = ["FlightGearSink", "parse_address"]

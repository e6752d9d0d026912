"""Strict reading of TOML data files.

`Table` wraps one TOML table and hands out typed values; every key read is ticked off, and
`done()` rejects whatever is left, so a typo is an error rather than a silently ignored setting.
Quantities carry their unit in the key (`altitude_ft`) and come back in SI.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from .errors import ConfigError
from .units import UNITS


def load_toml(path: Path | str) -> dict[str, Any]:
    """Parse a TOML file; a syntax error or a missing file is a ConfigError naming the file."""
    path = Path(path)
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise ConfigError(path, None, None, "file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(path, None, None, f"malformed TOML: {exc}") from None
    except OSError as exc:
        raise ConfigError(path, None, None, f"cannot read: {exc}") from None


class Table:
    """One TOML table of a file, read strictly."""

    def __init__(self, data: Any, file: Path | str, name: str):
        self.file, self.name = str(file), name
        if not isinstance(data, dict):
            raise ConfigError(file, name, None, f"expected a table, got {type(data).__name__}")
        self.data = data
        self._used: set[str] = set()

    def error(self, key: str | None, message: str) -> ConfigError:
        return ConfigError(self.file, self.name, key, message)

    def has(self, key: str) -> bool:
        return key in self.data

    def _take(self, key: str, default: Any, required: bool) -> Any:
        if key not in self.data:
            if required:
                raise self.error(key, "missing required key")
            return default
        self._used.add(key)
        return self.data[key]

    def str(self, key: str, default: str | None = None, *, required: bool = False,
            choices: list[str] | tuple[str, ...] | None = None) -> str | None:
        value = self._take(key, default, required)
        if value is None:
            return None
        if not isinstance(value, str):
            raise self.error(key, f"expected a string, got {value!r}")
        if choices is not None and value not in choices:
            raise self.error(key, f"unknown value {value!r}; expected one of: {', '.join(choices)}")
        return value

    def float(self, key: str, default: float | None = None, *, required: bool = False,
              min: float | None = None, max: float | None = None) -> float | None:
        value = self._take(key, default, required)
        if value is None:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(key, f"expected a number, got {value!r}")
        value = float(value)
        if min is not None and value < min:
            raise self.error(key, f"{value} is below the minimum {min}")
        if max is not None and value > max:
            raise self.error(key, f"{value} is above the maximum {max}")
        return value

    def int(self, key: str, default: int | None = None, *, required: bool = False) -> int | None:
        value = self._take(key, default, required)
        if value is None:
            return None
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, f"expected an integer, got {value!r}")
        return value

    def bool(self, key: str, default: bool | None = None, *, required: bool = False) -> bool | None:
        value = self._take(key, default, required)
        if value is None:
            return None
        if not isinstance(value, bool):
            raise self.error(key, f"expected true or false, got {value!r}")
        return value

    def floats(self, key: str, length: int | None = None, *, required: bool = False,
               default: list[float] | None = None) -> list[float] | None:
        value = self._take(key, default, required)
        if value is None:
            return None
        if not isinstance(value, list) or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            raise self.error(key, f"expected a list of numbers, got {value!r}")
        if length is not None and len(value) != length:
            raise self.error(key, f"expected {length} numbers, got {len(value)}")
        return [float(v) for v in value]

    def strings(self, key: str, *, required: bool = False,
                default: list[str] | None = None) -> list[str] | None:
        value = self._take(key, default, required)
        if value is None:
            return None
        if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
            raise self.error(key, f"expected a non-empty list of strings, got {value!r}")
        return list(value)

    def vectors(self, key: str, length: int, *, required: bool = False) -> list[list[float]] | None:
        """A non-empty list of number lists of one length, e.g. contact points [[x, y, z], ...]."""
        value = self._take(key, None, required)
        if value is None:
            return None
        if not isinstance(value, list) or not value:
            raise self.error(key, f"expected a non-empty list of [{length} numbers], got {value!r}")
        for i, v in enumerate(value):
            if not (isinstance(v, list) and len(v) == length and all(
                    isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)):
                raise self.error(key, f"entry {i + 1}: expected {length} numbers, got {v!r}")
        return [[float(x) for x in v] for v in value]

    def table(self, key: str, *, required: bool = False, name: str | None = None) -> Table | None:
        value = self._take(key, None, required)
        if value is None:
            return None
        return Table(value, self.file, name or (f"{self.name}.{key}" if self.name else key))

    def tables(self, key: str, *, required: bool = False, label: str | None = None) -> list[Table]:
        """An array of tables, each named `label N` (1-based), as in `segment 3`."""
        value = self._take(key, None, required)
        if value is None:
            return []
        if not isinstance(value, list) or not value:
            raise self.error(key, "expected a non-empty array of tables ([[...]])")
        return [Table(v, self.file, f"{label or key} {i + 1}") for i, v in enumerate(value)]

    def quantity(self, stem: str, kind: str, default: float | None = None, *,
                 required: bool = False, min: float | None = None, max: float | None = None,
                 positive: bool = False) -> float | None:
        """Read `stem_UNIT` for one unit of `kind` and return it in SI.

        Exactly one unit variant may be present; a key `stem_xyz` with a unit of another kind
        (say `altitude_kt`) is a wrong-unit error.
        """
        units = UNITS[kind]
        found = [u for u in units if f"{stem}_{u}" in self.data]
        if len(found) > 1:
            raise self.error(stem, f"given in more than one unit: {', '.join(f'{stem}_{u}' for u in found)}")
        if not found:
            for other_kind, other_units in UNITS.items():
                for u in other_units:
                    if f"{stem}_{u}" in self.data and other_kind != kind:
                        raise self.error(f"{stem}_{u}", f"wrong unit: {stem} is a {kind}, "
                                         f"use one of {', '.join(stem + '_' + x for x in units)}")
            if required:
                raise self.error(f"{stem}_{next(iter(units))}",
                                 f"missing; give {stem} as one of {', '.join(stem + '_' + x for x in units)}")
            return default
        unit = found[0]
        key = f"{stem}_{unit}"
        value = self.float(key) * units[unit]
        if positive and not value > 0:
            raise self.error(key, f"must be positive, got {self.data[key]}")
        if min is not None and value < min:
            raise self.error(key, f"{self.data[key]} is below the minimum ({min:g} in SI)")
        if max is not None and value > max:
            raise self.error(key, f"{self.data[key]} is above the maximum ({max:g} in SI)")
        return value

    def done(self) -> None:
        """Reject every key that was not read."""
        unknown = [k for k in self.data if k not in self._used]
        if unknown:
            raise self.error(unknown[0], "unknown key" + (
                f" (also unknown: {', '.join(unknown[1:])})" if len(unknown) > 1 else ""))

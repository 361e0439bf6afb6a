"""Named entries of a shipped JSON file (profiles, simulated users): load them, or resolve a name, a dict
or an object to one."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Callable, Mapping, TypeVar

T = TypeVar("T")


def load_named(path: str | Path, cls: Any) -> dict[str, Any]:
    """Every entry of a JSON object file as ``cls.from_dict(entry, name=key)``; keys starting with ``_`` are notes."""
    raw = json.loads(Path(path).read_text())
    return {name: cls.from_dict(d, name=name) for name, d in raw.items() if not name.startswith("_")}


def resolve_named(value: Any, cls: type[T], load: Callable[[], Mapping[str, T]], kind: str) -> T:
    """``value`` as is if a ``cls``, built from a dict, or looked up by name in ``load()``."""
    if isinstance(value, cls):
        return value
    if isinstance(value, Mapping):
        return cls.from_dict(value, name=value.get("name", "custom"))  # type: ignore[attr-defined]
    known = load()
    if value not in known:
        raise KeyError(f"unknown {kind} {value!r}; known: {sorted(known)}")
    return known[value]

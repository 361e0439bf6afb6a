"""The lock files pin every dependency pyproject.toml names, at versions it allows (``make lock`` regenerates them)."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;]+)")


def pins(name: str) -> dict[str, set[str]]:
    """Package → the versions a lock file pins it at (a universal lock may pin one per platform or Python)."""
    out: dict[str, set[str]] = {}
    for line in (ROOT / "requirements" / name).read_text().splitlines():
        m = PIN.match(line)
        if m:
            out.setdefault(canonicalize_name(m.group(1)), set()).add(m.group(2))
    return out


def declared(with_extras: bool) -> list[Requirement]:
    """The project's own requirements: its dependencies, and with ``with_extras`` those of every extra."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    optional = project.get("optional-dependencies", {}) if with_extras else {}
    reqs = [Requirement(r) for r in project.get("dependencies", [])]
    for extra in optional:
        reqs += [Requirement(r) for r in optional.get(extra, [])]
    return [r for r in reqs if canonicalize_name(r.name) != "socialdm"]


def unmet(lock: dict[str, set[str]], reqs: list[Requirement]) -> list[str]:
    return [str(r) for r in reqs if not any(r.specifier.contains(v, prereleases=True)
                                            for v in lock.get(canonicalize_name(r.name), ()))]


def test_the_full_lock_pins_every_dependency_within_its_range():
    assert unmet(pins("all.txt"), declared(with_extras=True)) == []


def test_the_server_lock_pins_the_dependencies_at_the_full_locks_versions():
    server, full = pins("server.txt"), pins("all.txt")
    assert unmet(server, declared(with_extras=False)) == []
    assert {n: v for n, v in server.items() if not v <= full.get(n, set())} == {}

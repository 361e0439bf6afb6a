"""Template data for the NLG: loading and layering the data files, choosing among variants, filling fields.

A domain's templates are the generic file (``data/generic.json``) overlaid with, in order, the package's
``data/<domain key>.json``, the domain folder's own ``nlg.json`` and any templates passed in. Dicts merge
key by key; any other value (a string, a list of variants) replaces the one below it.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from dm_core.domain import Domain

DATA_DIR = Path(__file__).resolve().parent / "data"
_FIELD = re.compile(r"\{(\w+)\}")


class TemplateError(KeyError):
    """A template names a field that the renderer did not supply."""


def deep_merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    """``over`` laid on ``base``: nested dicts merge, everything else is replaced."""
    out = dict(base)
    for key, value in over.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = value
    return out


def _read(source: str | Path | Mapping[str, Any]) -> dict[str, Any]:
    if isinstance(source, Mapping):
        return dict(source)
    return json.loads(Path(source).read_text(encoding="utf-8"))


def template_files(domain: Domain) -> list[Path]:
    """The data files that apply to a domain, lowest priority first (only those that exist)."""
    files = [DATA_DIR / "generic.json", DATA_DIR / f"{domain.key}.json"]
    if domain.source:
        src = Path(domain.source)
        files.append((src if src.is_dir() else src.parent) / "nlg.json")
    return [f for f in files if f.is_file()]


def load_templates(domain: Domain, extra: str | Path | Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The layered template data for a domain, with ``extra`` (a file or a dict) on top."""
    spec: dict[str, Any] = {}
    for f in template_files(domain):
        spec = deep_merge(spec, _read(f))
    if extra is not None:
        spec = deep_merge(spec, _read(extra))
    return spec


_SHARED: dict[tuple, dict[str, Any]] = {}


def shared_templates(domain: Domain) -> dict[str, Any]:
    """``load_templates(domain)`` read once per set of files (re-read when one changes); treat as read-only."""
    key = tuple((str(f), f.stat().st_mtime_ns) for f in template_files(domain))
    spec = _SHARED.get(key)
    if spec is None:
        if len(_SHARED) >= 64:
            _SHARED.clear()
        spec = _SHARED[key] = load_templates(domain)
    return spec


class Chooser:
    """Picks one of several variants with the injected rng; always the first when there is no rng."""

    def __init__(self, rng: np.random.Generator | None = None) -> None:
        self.rng = rng

    def pick(self, options: str | Sequence[str]) -> str:
        if isinstance(options, str):
            return options
        if not options:
            raise ValueError("no template variants to choose from")
        if self.rng is None or len(options) == 1:
            return options[0]
        return options[int(self.rng.integers(len(options)))]


def fields_of(template: str) -> set[str]:
    return set(_FIELD.findall(template))


def fill(template: str, **fields: Any) -> str:
    """Substitute ``{field}`` markers; a marker without a value raises TemplateError."""

    def sub(m: re.Match[str]) -> str:
        value = fields.get(m.group(1))
        if value is None:
            raise TemplateError(f"template {template!r} needs the field {m.group(1)!r}")
        return str(value)

    return _FIELD.sub(sub, template)


def usable(variants: str | Sequence[str], **fields: Any) -> list[str]:
    """The variants whose every field has a value."""
    opts = [variants] if isinstance(variants, str) else list(variants)
    have = {k for k, v in fields.items() if v is not None}
    return [t for t in opts if fields_of(t) <= have]

"""Load a domain: socialdm's own JSON format, or PyDial's ``<Domain>-rules.json`` + ``<Domain>-dbase.db``."""

from __future__ import annotations

import functools
import json
import sqlite3
from pathlib import Path

from dm_core.domain.database import VenueDB
from dm_core.domain.ontology import Domain

DATA_DIR = Path(__file__).resolve().parent / "data"
NOT_AVAILABLE = "not available"


class DomainError(ValueError):
    """A domain that cannot be found or whose files are inconsistent."""


def shipped_domains() -> list[str]:
    """Names of the domains shipped inside the package."""
    return sorted(p.name for p in DATA_DIR.iterdir() if p.is_dir())


def _read_synonyms(folder: Path) -> dict:
    f = folder / "synonyms.json"
    return json.loads(f.read_text()) if f.exists() else {}


def _load_native(folder: Path) -> Domain:
    onto = json.loads((folder / "ontology.json").read_text())
    venues = json.loads((folder / "venues.json").read_text())
    informable = {s: tuple(v) for s, v in onto["informable"].items()}
    entity_slot = onto.get("entity_slot")
    types = onto.get("types") or {}
    for slot_list in types.values():
        for s in slot_list:
            if s not in informable:
                raise DomainError(f"{folder}: type slot {s!r} is not informable")
    for v in venues:
        for s, val in v.items():
            if s in informable and val not in informable[s]:
                raise DomainError(f"{folder}: venue {v.get('name')!r} has {s}={val!r}, not in the ontology")
    return Domain(
        name=onto["name"], informable=informable, requestable=tuple(onto["requestable"]),
        system_requestable=tuple(onto.get("system_requestable", informable)),
        db=VenueDB(venues, informable), entity_slot=entity_slot,
        entity_types=tuple(types) if types else (onto.get("entity", "venue"),),
        slots_by_type={t: tuple(s) for t, s in types.items()},
        slot_labels=onto.get("slot_labels", {}), synonyms=_read_synonyms(folder),
        description=onto.get("description", ""), source=str(folder),
    )


def load_pydial(rules_path: Path, db_path: Path | None = None, name: str | None = None) -> Domain:
    """Load a PyDial-format domain; the DB table is named after the domain."""
    rules_path = Path(rules_path)
    stem = rules_path.name.removesuffix("-rules.json")
    db_path = Path(db_path) if db_path else rules_path.with_name(f"{stem}-dbase.db")
    if not db_path.exists():
        raise DomainError(f"no database {db_path} beside {rules_path}")
    rules = json.loads(rules_path.read_text())
    informable = {s: tuple(str(x) for x in vals) for s, vals in rules["informable"].items() if s != "name"}
    con = sqlite3.connect(f"file:{db_path}?mode=ro", uri=True)
    try:
        tables = [r[0] for r in con.execute("select name from sqlite_master where type='table'")]
        table = stem if stem in tables else (tables[0] if len(tables) == 1 else None)
        if table is None:
            raise DomainError(f"{db_path}: no table named {stem!r}")
        cur = con.execute(f'select * from "{table}"')
        cols = [c[0] for c in cur.description]
        venues = []
        for row in cur:
            v = {c: str(x).lower() for c, x in zip(cols, row) if x is not None and str(x).lower() != NOT_AVAILABLE and c != "id"}
            venues.append(v)
    finally:
        con.close()
    kind = str(rules.get("type", "venue"))
    requestable = tuple(rules.get("requestable", ()))
    folder = rules_path.parent
    return Domain(
        name=name or stem, informable=informable, requestable=requestable,
        system_requestable=tuple(rules.get("system_requestable", informable)),
        db=VenueDB(venues, informable), entity_slot=None, entity_types=(kind,),
        slots_by_type={kind: tuple(informable)}, synonyms=_read_synonyms(folder),
        description=f"PyDial domain {stem}", source=str(rules_path),
    )


@functools.lru_cache(maxsize=16)
def load_domain(name_or_path: str = "towninfo") -> Domain:
    """A shipped domain by name (``towninfo``, ``camrestaurants``), or a folder / rules file on disk."""
    key = str(name_or_path)
    shipped = {p.lower(): DATA_DIR / p for p in shipped_domains()}
    path = shipped.get(key.lower(), Path(key))
    if path.is_file() and path.name.endswith("-rules.json"):
        return load_pydial(path)
    if path.is_dir():
        if (path / "ontology.json").exists():
            return _load_native(path)
        rules = sorted(path.glob("*-rules.json"))
        if len(rules) == 1:
            return load_pydial(rules[0], name=rules[0].name.removesuffix("-rules.json"))
    raise DomainError(f"unknown domain {key!r}: not one of {shipped_domains()} nor a domain folder or rules file")

"""Study configuration (TOML): conditions, seeds, dialogues, user/error settings, grids and profile switches.

``[user]`` names the simulated user (``user``, default ``socialdm``) and the error model (``error_model``,
default ``beta``) beside the profile and error rate; both can be grid keys; ``[test] users = [...]`` tests
every checkpoint against those users too (one ``<unit>.test.<user>.csv`` each; same goals).

``action_set`` (default ``his``) and ``scratch`` (default false) at the top level choose the summary actions of
every condition (a condition entry may set its own); both can be grid keys.

The appraisal noise forms (``p_flip``, ``coverage``, ``coverage_neg``, ``delay``, ``disagree``; docs/simulation.md)
are user keys: in ``[user]``, as grid keys, or in ``points``, a list of settings run one after another instead of
crossed (``points = [{}, {delay = 0.5}, {disagree = 0.5}]``; crossed with the grid when both are given). Every
key is checked when the file is read.
"""

from __future__ import annotations

import itertools
import json
import tomllib
import zlib
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from dm_core.experiments.conditions import Condition, get_condition
from dm_core.simulation.appraisal import AppraisalConfig, noise_params
from dm_core.simulation.behaviour import get_user
from dm_core.simulation.errors import DEFAULT_ERROR_MODEL, ERROR_MODELS
from dm_core.summary import check_action_set, check_bye_rule

CONFIG_DIR = Path(__file__).resolve().parent / "configs"
USER_KEYS = ("profile", "error_rate", "nbest", "p_flip", "coverage", "coverage_neg", "delay", "disagree", "user",
             "error_model")
CONDITION_KEYS = ("action_set", "scratch")  # study-wide settings of every condition (top level or grid)
LEARNER_KEYS = ("eta", "lam", "beta", "beta0")  # grid keys that go to the learner (Unit.resolved_condition)
SETTING_KEYS = USER_KEYS + LEARNER_KEYS + CONDITION_KEYS


@dataclass(frozen=True)
class Setting:
    """One point of the study's grid: the user and learner parameters every condition is run under."""

    values: tuple[tuple[str, Any], ...]

    @property
    def key(self) -> str:
        return ",".join(f"{k}={v}" for k, v in self.values) or "default"

    def as_dict(self) -> dict[str, Any]:
        return dict(self.values)


@dataclass
class Study:
    """A parsed study config. ``units()`` lists every (condition, setting, seed) run."""

    name: str
    domain: str = "towninfo"
    description: str = ""
    dialogues: int = 1000
    seeds: int = 20
    seed_base: int = 0
    block: int = 25
    checkpoints: tuple[int, ...] = (100, 200, 400, 1000)
    compare_to: str | None = "baseline"
    user: dict[str, Any] = field(default_factory=lambda: {"profile": "average", "error_rate": 0.15, "nbest": 3,
                                                          "p_flip": 0.0, "coverage": 1.0})
    test_every: int = 100
    test_dialogues: int = 200
    test_users: list[str] = field(default_factory=list)
    max_turns: int = 30
    bye_rule: str = "strict"
    objective_lam: float = 1.0
    conditions: list[Condition] = field(default_factory=list)
    labels: list[str] = field(default_factory=list)
    grid: dict[str, list[Any]] = field(default_factory=dict)
    points: list[dict[str, Any]] = field(default_factory=list)
    switch: dict[str, Any] | None = None
    verdict: dict[str, Any] | None = None
    source: str = ""

    def settings(self) -> list[Setting]:
        """The grid's combinations, each crossed with every point of ``points`` (when there are any)."""
        keys = list(self.grid)
        combos = [tuple(zip(keys, combo)) for combo in itertools.product(*(self.grid[k] for k in keys))]
        return [Setting(combo + tuple(point.items())) for combo in combos for point in (self.points or [{}])]

    def user_params(self, setting: Setting) -> dict[str, Any]:
        """The simulated user's parameters under ``setting``: ``[user]`` with the setting's user keys over it."""
        return {**self.user, **{k: v for k, v in setting.values if k in USER_KEYS}}

    def units(self) -> list["Unit"]:
        return [Unit(self, label, cond, setting, self.seed_base + s)
                for setting in self.settings() for label, cond in zip(self.labels, self.conditions)
                for s in range(self.seeds)]

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["conditions"] = [{"label": lab, **c.to_dict()} for lab, c in zip(self.labels, self.conditions)]
        d.pop("labels")
        if not self.test_users:  # absent, as before there were several users: old run folders still resume
            d.pop("test_users")
        if not self.points:  # likewise
            d.pop("points")
        if self.verdict is None:
            d.pop("verdict")
        return d


@dataclass(frozen=True)
class Unit:
    """One training run: a condition under one setting with one seed."""

    study: Study
    label: str
    condition: Condition
    setting: Setting
    seed: int

    @property
    def id(self) -> str:
        safe = self.setting.key.replace("=", "").replace(",", "_").replace(".", "p")
        return f"{self.label}__{safe}__s{self.seed}"

    def user_params(self) -> dict[str, Any]:
        return self.study.user_params(self.setting)

    def resolved_condition(self) -> Condition:
        """The condition with grid values that belong to the learner (eta, lam, beta...) applied."""
        cond = self.condition
        for k, v in self.setting.values:
            if k == "eta":
                cond = cond.with_overrides(ktd={"eta": v})
            elif k == "lam" and cond.shaping != "none":
                cond = cond.with_overrides(shaping_params={"lam": v})
            elif k in ("beta", "beta0"):
                cond = cond.with_overrides(exploration={k: v})
            elif k in CONDITION_KEYS:
                cond = cond.with_overrides(**{k: v})
        return cond

    def stream(self, *parts: Any) -> list[int]:
        """Entropy for a seeded stream: same seed and setting give every condition the same users."""
        return [self.seed, zlib.crc32(self.setting.key.encode()), *(zlib.crc32(str(p).encode()) for p in parts)]


def _condition_from(entry: dict[str, Any], defaults: dict[str, Any] | None = None) -> tuple[str, Condition]:
    entry = {**(defaults or {}), **entry}
    label = entry.pop("label", None) or entry.get("name")
    base = entry.pop("base", None) or entry.pop("name")
    return label, get_condition(base, **entry)


def _check_settings(study: Study, path: Path) -> None:
    """Refuse unknown user, grid and point keys, repeated points, and appraisal noise out of range."""
    unknown = sorted(set(study.user) - set(USER_KEYS))
    if unknown:
        raise ValueError(f"{path}: unknown [user] keys {unknown}; known: {list(USER_KEYS)}")
    if not all(isinstance(p, dict) for p in study.points):
        raise ValueError(f"{path}: points must be a list of tables, e.g. points = [{{}}, {{delay = 0.5}}]")
    for where, keys in [("grid", list(study.grid)), *(("points", list(p)) for p in study.points)]:
        unknown = sorted(set(keys) - set(SETTING_KEYS))
        if unknown:
            raise ValueError(f"{path}: unknown {where} keys {unknown}; known: {list(SETTING_KEYS)}")
        if where == "points" and set(keys) & set(study.grid):
            raise ValueError(f"{path}: {sorted(set(keys) & set(study.grid))} are both grid keys and point keys")
    if len({tuple(sorted(p.items())) for p in study.points}) != len(study.points):
        raise ValueError(f"{path}: two points are the same setting")
    for setting in study.settings():
        try:
            AppraisalConfig(**noise_params(study.user_params(setting)))
        except ValueError as e:
            raise ValueError(f"{path}: setting {setting.key}: {e}") from None


VERDICT_KEYS = {"primary": "checkpoints whose greedy test success is in the primary family (with the AUC 0–400)",
                "margin": "points: refuted when every policy-invariant variant's AUC interval lies below it"}


def _verdict_rule(raw: dict[str, Any] | None, study: Study, path: Path) -> dict[str, Any] | None:
    """A protocol's support/refute rule (``[verdict]``; docs/protocols/e1-his-scratch.md §11), checked."""
    if raw is None:
        return None
    unknown = sorted(set(raw) - set(VERDICT_KEYS))
    if unknown:
        raise ValueError(f"{path}: unknown [verdict] keys {unknown}; known: {sorted(VERDICT_KEYS)}")
    primary = [int(c) for c in raw.get("primary", study.checkpoints)]
    if not primary or not set(primary) <= set(study.checkpoints):
        raise ValueError(f"{path}: [verdict] primary {primary} must be among the checkpoints {list(study.checkpoints)}")
    if study.dialogues < 400 or study.compare_to is None:
        raise ValueError(f"{path}: [verdict] needs a compare_to baseline and at least 400 dialogues (its AUC is 0–400)")
    return {"primary": primary, "margin": float(raw.get("margin", 2.0))}


def find_config(name_or_path: str) -> Path:
    """A config file path, or the name of a shipped config (e.g. ``e1``)."""
    p = Path(name_or_path)
    if p.exists():
        return p
    for cand in (CONFIG_DIR / f"{name_or_path}.toml", *CONFIG_DIR.glob(f"{name_or_path}*.toml")):
        if cand.exists():
            return cand
    raise FileNotFoundError(f"no study config {name_or_path!r} (shipped: {', '.join(sorted(c.stem for c in CONFIG_DIR.glob('*.toml')))})")


def load_study(name_or_path: str, *, seeds: int | None = None, dialogues: int | None = None,
               action_set: str | None = None, scratch: bool | None = None) -> Study:
    """Parse a study config; ``seeds``/``dialogues`` override the file (for quick runs), ``action_set`` and
    ``scratch`` every condition's (and the file's top-level keys)."""
    path = find_config(name_or_path)
    raw = tomllib.loads(path.read_text())
    study = Study(name=raw.get("name", path.stem), source=str(path))
    for key in ("domain", "description", "dialogues", "seeds", "seed_base", "block", "compare_to", "max_turns", "bye_rule",
                "objective_lam"):
        if key in raw:
            setattr(study, key, raw[key])
    check_bye_rule(study.bye_rule)
    if "checkpoints" in raw:
        study.checkpoints = tuple(raw["checkpoints"])
    study.user = {**study.user, **raw.get("user", {})}
    test = raw.get("test", {})
    study.test_every = test.get("every", study.test_every)
    study.test_dialogues = test.get("dialogues", study.test_dialogues)
    study.test_users = list(test.get("users", []))
    study.grid = {k: list(v) for k, v in raw.get("grid", {}).items()}
    study.points = [dict(p) for p in raw.get("points", [])]
    _check_settings(study, path)
    for name in study.test_users + [study.user.get("user")] + list(study.grid.get("user", [])):
        get_user(name)
    for name in [study.user.get("error_model")] + list(study.grid.get("error_model", [])):
        if (name or DEFAULT_ERROR_MODEL) not in ERROR_MODELS:
            raise ValueError(f"{path}: unknown error model {name!r}; known: {sorted(ERROR_MODELS)}")
    study.switch = raw.get("switch")
    study.verdict = _verdict_rule(raw.get("verdict"), study, path)
    defaults = {k: raw[k] for k in CONDITION_KEYS if k in raw}
    forced = {k: v for k, v in (("action_set", action_set), ("scratch", scratch)) if v is not None}
    defaults.update(forced)
    for name in [defaults.get("action_set", "his")] + list(study.grid.get("action_set", [])):
        try:
            check_action_set(name)
        except ValueError as e:
            raise ValueError(f"{path}: {e}") from None
    for entry in raw.get("conditions", [{"name": "baseline"}]):
        label, cond = _condition_from(entry, defaults)
        if forced:
            cond = cond.with_overrides(**forced)
        study.labels.append(label)
        study.conditions.append(cond)
    if len(set(study.labels)) != len(study.labels):
        raise ValueError(f"{path}: condition labels must be unique")
    if seeds is not None:
        study.seeds = seeds
    if dialogues is not None:
        study.dialogues = dialogues
        study.checkpoints = tuple(c for c in study.checkpoints if c <= dialogues) or (dialogues,)
    if study.compare_to is not None and study.compare_to not in study.labels:
        study.compare_to = None
    json.dumps(study.to_dict())  # configs must be JSON-safe: they are recorded with the results
    return study

"""Run a study: every (condition, setting, seed) unit in parallel, resumable, one CSV per unit."""

from __future__ import annotations

import csv
import io
import json
import os
import subprocess
import time
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np

from dm_core import __version__
from dm_core.agent import Agent, build_agent
from dm_core.dialogue import Dialogue
from dm_core.domain import Domain, load_domain
from dm_core.experiments.conditions import Condition
from dm_core.experiments.config import Study, Unit
from dm_core.experiments.episode import EpisodeResult, run_episode
from dm_core.policy import Policy
from dm_core.simulation import UserSimulator
from dm_core.simulation.appraisal import noise_params
from dm_core.simulation.behaviour import DEFAULT_USER

LEARN_FIELDS = ["dialogue", "success", "task_return", "turns", "shaped_return", "appraisals_pos",
                "appraisals_neg", "updates", "ended_by", "wasted"]
TEST_FIELDS = ["dialogue", "test_success", "test_return", "test_turns"]


def code_version() -> str:
    """The package version plus the git commit of the checkout, when there is one."""
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, timeout=5,
                             cwd=Path(__file__).resolve().parent)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True,
                               text=True, timeout=5, cwd=Path(__file__).resolve().parent)
        if rev.returncode == 0:
            return f"{__version__}+g{rev.stdout.strip()}{'.dirty' if dirty.stdout.strip() else ''}"
    except (OSError, subprocess.SubprocessError):
        pass
    return __version__


def make_user(domain: Domain, params: dict[str, Any], cues: str, rng: np.random.Generator) -> UserSimulator:
    """The simulated user of a unit's user parameters (``config.USER_KEYS``); absent noise keys are noiseless."""
    noise = noise_params(params)
    return UserSimulator(domain, profile=params.get("profile", "average"), error_rate=params.get("error_rate", 0.15),
                         nbest=params.get("nbest", 3), rng=rng, cues=cues, user=params.get("user"),
                         error_model=params.get("error_model"), **noise)


def evaluate(policy: Policy, domain: Domain, params: dict[str, Any], n: int, rng_entropy: list[int],
             max_turns: int = 30, bye_rule: str = "strict") -> list[EpisodeResult]:
    """Greedy test dialogues: no learning, no exploration, a user stream of their own."""
    user = make_user(domain, params, "all", np.random.default_rng(rng_entropy + [1]))
    drng = np.random.default_rng(rng_entropy + [2])
    out = []
    for _ in range(n):
        dlg = Dialogue(domain, policy, rng=drng, explore=False, max_turns=max_turns, bye_rule=bye_rule)
        out.append(run_episode(dlg, user, policy, None, learn=False))
    return out


def train(agent: Agent, domain: Domain, condition: Condition, params: dict[str, Any], dialogues: int,
          seed_entropy: list[int], *, max_turns: int = 30, bye_rule: str = "strict",
          switch: dict[str, Any] | None = None,
          on_dialogue: Callable[[int, EpisodeResult], None] | None = None,
          on_checkpoint: Callable[[int], None] | None = None, checkpoint_every: int = 0) -> list[EpisodeResult]:
    """Train ``agent`` (from ``build_agent(condition, domain)``) online for ``dialogues`` simulated dialogues."""
    user = make_user(domain, params, condition.cues, np.random.default_rng(seed_entropy + [1]))
    drng = np.random.default_rng(seed_entropy + [2])
    policy, shaper = agent.policy, agent.shaper
    results = []
    if on_checkpoint and checkpoint_every:
        on_checkpoint(0)
    for i in range(1, dialogues + 1):
        if switch and i == int(switch["after"]) + 1:
            user.set_profile(switch["profile"])
        dlg = Dialogue(domain, policy, rng=drng, explore=True, max_turns=max_turns, bye_rule=bye_rule)
        res = run_episode(dlg, user, policy, shaper, learn=agent.learns)
        results.append(res)
        if on_dialogue:
            on_dialogue(i, res)
        if on_checkpoint and checkpoint_every and i % checkpoint_every == 0:
            on_checkpoint(i)
    return results


@dataclass
class UnitResult:
    """What one unit produced: its CSVs (file name -> text: ``<id>.csv``, ``<id>.test.csv`` and one
    ``<id>.test.<user>.csv`` per other test user) and its metadata; ``save`` writes them."""

    id: str
    files: dict[str, str]
    meta: dict[str, Any]

    def save(self, out_dir: Path) -> None:
        """Write the CSVs and, last, ``<id>.json`` (which marks the unit done)."""
        out = out_dir / "units"
        out.mkdir(parents=True, exist_ok=True)
        for name, text in (*self.files.items(), (f"{self.id}.json", json.dumps(self.meta, indent=1))):
            tmp = out / (name + ".tmp")
            with tmp.open("w", newline="") as f:
                f.write(text)
            os.replace(tmp, out / name)


def run_unit(unit: Unit) -> UnitResult:
    """Run one unit (learning context, and the test context at every checkpoint); nothing is written here, so
    a unit can run on another machine."""
    domain = load_domain(unit.study.domain)
    cond = unit.resolved_condition()
    params = unit.user_params()
    agent = build_agent(cond, domain)
    policy = agent.policy
    study = unit.study
    started = time.perf_counter()
    learn_rows: list[dict[str, Any]] = []
    test_rows: list[dict[str, Any]] = []

    def on_dialogue(i: int, res: EpisodeResult) -> None:
        learn_rows.append({"dialogue": i, **res.row()})

    other_rows: dict[str, list[dict[str, Any]]] = {u: [] for u in study.test_users}

    def test_row(i: int, test_params: dict[str, Any]) -> dict[str, Any]:
        res = evaluate(policy, domain, test_params, study.test_dialogues, unit.stream("test", i), study.max_turns,
                       study.bye_rule)
        return {"dialogue": i, "test_success": float(np.mean([r.success for r in res])),
                "test_return": float(np.mean([r.task_return for r in res])),
                "test_turns": float(np.mean([r.turns for r in res]))}

    def on_checkpoint(i: int) -> None:
        test_params = dict(params)
        if study.switch and i > int(study.switch["after"]):
            test_params["profile"] = study.switch["profile"]
        test_rows.append(test_row(i, test_params))
        if i not in study.checkpoints:  # the other users are tested at the reported checkpoints only
            return
        for u, rows in other_rows.items():  # the same goals (same stream), another simulated user
            rows.append(test_rows[-1] if u == (params.get("user") or DEFAULT_USER) else test_row(i, {**test_params, "user": u}))

    train(agent, domain, cond, params, study.dialogues, unit.stream("train", unit.label), max_turns=study.max_turns,
          bye_rule=study.bye_rule, switch=study.switch, on_dialogue=on_dialogue, on_checkpoint=on_checkpoint,
          checkpoint_every=study.test_every if study.test_dialogues else 0)
    elapsed = time.perf_counter() - started
    meta = {"id": unit.id, "label": unit.label, "setting": unit.setting.as_dict(), "seed": unit.seed,
            "condition": cond.to_dict(), "user": params, "seconds": elapsed,
            "train_dialogues_per_s": study.dialogues / elapsed if elapsed else None,
            "policy_version": getattr(policy, "version", 0), "code_version": code_version()}
    files = {f"{unit.id}.csv": _csv_text(LEARN_FIELDS, learn_rows), f"{unit.id}.test.csv": _csv_text(TEST_FIELDS, test_rows),
             **{f"{unit.id}.test.{u}.csv": _csv_text(TEST_FIELDS, rows) for u, rows in other_rows.items()}}
    return UnitResult(unit.id, files, meta)


def _csv_text(fields: list[str], rows: list[dict[str, Any]]) -> str:
    f = io.StringIO(newline="")
    w = csv.DictWriter(f, fieldnames=fields)
    w.writeheader()
    w.writerows(rows)
    return f.getvalue()


def pending_units(study: Study, out_dir: Path) -> list[Unit]:
    return [u for u in study.units() if not (out_dir / "units" / f"{u.id}.json").exists()]


REPORT_ONLY = ("objective_lam", "source", "verdict")  # study keys that do not change the runs


def _runs_part(study: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in study.items() if k not in REPORT_ONLY}


def run_study(study: Study, out_dir: Path, workers: int | None = None, progress: bool = True,
              scheduler: str | None = None) -> Path:
    """Run every pending unit of a study (resumable) and write the report; returns the summary path.

    Units run in a local process pool of ``workers`` processes (in this process with 1), or, given the address
    of a Dask scheduler (``tcp://host:port``), on that cluster's workers; either way this process writes the
    results as they come back, so the workers need the package but not the output folder.
    """
    from dm_core.experiments.report import write_report

    out_dir.mkdir(parents=True, exist_ok=True)
    manifest = out_dir / "study.json"
    record = {"study": json.loads(json.dumps(study.to_dict())), "code_version": code_version()}
    if manifest.exists():
        previous = json.loads(manifest.read_text())
        if _runs_part(previous["study"]) != _runs_part(record["study"]):
            raise SystemExit(f"{out_dir} holds results of a different config; use another --out")
        record["code_versions"] = sorted(set(previous.get("code_versions", [previous["code_version"]]) + [record["code_version"]]))
    manifest.write_text(json.dumps(record, indent=1))
    todo = pending_units(study, out_dir)
    total = len(study.units())
    bar = _progress(total, total - len(todo), progress, study.name)
    if todo and scheduler is None and (workers or os.cpu_count() or 1) == 1:
        for u in todo:
            run_unit(u).save(out_dir)
            bar.update(1)
    elif todo:
        with _executor(workers, scheduler) as pool:
            for fut in as_completed([pool.submit(run_unit, u) for u in todo]):
                fut.result().save(out_dir)
                bar.update(1)
    bar.close()
    return write_report(study, out_dir)


@contextmanager
def _executor(workers: int | None, scheduler: str | None) -> Iterator[Executor]:
    """A local process pool, or an executor on the Dask cluster whose scheduler is at ``scheduler``."""
    if scheduler is None:
        with ProcessPoolExecutor(max_workers=workers or os.cpu_count() or 1) as pool:
            yield pool
        return
    try:
        from distributed import Client
    except ImportError:
        raise SystemExit("--scheduler needs dask's distributed package: pip install 'socialdm[experiments]'") from None
    with Client(scheduler) as client:
        with client.get_executor(pure=False) as pool:
            yield pool


class _NoBar:
    def update(self, n: int = 1) -> None: ...
    def close(self) -> None: ...


def _progress(total: int, done: int, enabled: bool, name: str) -> Any:
    """Units done of the study's total, with the rate and the estimated time left (tqdm, on stderr)."""
    if not enabled:
        return _NoBar()
    try:
        from tqdm import tqdm
    except ImportError:
        return _NoBar()
    return tqdm(total=total, initial=done, desc=name, unit="unit", smoothing=0.1)

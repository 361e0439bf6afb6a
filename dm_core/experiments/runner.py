"""Run a study: every (condition, setting, seed) unit in parallel, resumable, one CSV per unit."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any, Callable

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
from dm_core.simulation.behaviour import DEFAULT_USER

LEARN_FIELDS = ["dialogue", "success", "task_return", "turns", "shaped_return", "appraisals_pos",
                "appraisals_neg", "updates", "ended_by"]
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
    return UserSimulator(domain, profile=params.get("profile", "average"), error_rate=params.get("error_rate", 0.15),
                         nbest=params.get("nbest", 3), rng=rng, p_flip=params.get("p_flip", 0.0),
                         coverage=params.get("coverage", 1.0), cues=cues, user=params.get("user"),
                         error_model=params.get("error_model"))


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


def run_unit(unit: Unit, out_dir: str) -> dict[str, Any]:
    """Run one unit and write ``<id>.csv`` (learning context) and ``<id>.test.csv`` (test context)."""
    out = Path(out_dir) / "units"
    out.mkdir(parents=True, exist_ok=True)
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
    _write_csv(out / f"{unit.id}.csv", LEARN_FIELDS, learn_rows)
    _write_csv(out / f"{unit.id}.test.csv", TEST_FIELDS, test_rows)
    for u, rows in other_rows.items():
        _write_csv(out / f"{unit.id}.test.{u}.csv", TEST_FIELDS, rows)
    meta = {"id": unit.id, "label": unit.label, "setting": unit.setting.as_dict(), "seed": unit.seed,
            "condition": cond.to_dict(), "user": params, "seconds": elapsed,
            "train_dialogues_per_s": study.dialogues / elapsed if elapsed else None,
            "policy_version": getattr(policy, "version", 0)}
    tmp = out / f"{unit.id}.json.tmp"
    tmp.write_text(json.dumps(meta, indent=1))
    os.replace(tmp, out / f"{unit.id}.json")  # the .json marks the unit done (resume skips it)
    return meta


def _write_csv(path: Path, fields: list[str], rows: list[dict[str, Any]]) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    with tmp.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, path)


def pending_units(study: Study, out_dir: Path) -> list[Unit]:
    return [u for u in study.units() if not (out_dir / "units" / f"{u.id}.json").exists()]


REPORT_ONLY = ("objective_lam",)  # study keys that change the report, not the runs


def _runs_part(study: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in study.items() if k not in REPORT_ONLY}


def run_study(study: Study, out_dir: Path, workers: int | None = None, progress: bool = True) -> Path:
    """Run every pending unit of a study (resumable) and write the report; returns the summary path."""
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
    workers = workers or os.cpu_count() or 1
    bar = _progress(total, total - len(todo), progress, study.name)
    if workers == 1:
        for u in todo:
            run_unit(u, str(out_dir))
            bar.update(1)
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = [pool.submit(run_unit, u, str(out_dir)) for u in todo]
            for fut in as_completed(futures):
                fut.result()
                bar.update(1)
    bar.close()
    return write_report(study, out_dir)


class _NoBar:
    def update(self, n: int = 1) -> None: ...
    def close(self) -> None: ...


def _progress(total: int, done: int, enabled: bool, name: str) -> Any:
    if not enabled:
        return _NoBar()
    try:
        from tqdm import tqdm
    except ImportError:
        return _NoBar()
    return tqdm(total=total, initial=done, desc=name, unit="run")

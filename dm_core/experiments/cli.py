"""Handlers of ``socialdm simulate``, ``train`` and ``experiment``."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path


from dm_core.agent import build_agent
from dm_core.domain import load_domain
from dm_core.experiments.conditions import get_condition
from dm_core.experiments.runner import code_version, evaluate, train
from dm_core.experiments.stats import mean_ci, proportion_ci
from dm_core.simulation.appraisal import AppraisalConfig, noise_params


def _load(policy_arg: str, domain):
    if policy_arg == "random":
        return build_agent(get_condition("random"), domain).policy
    from dm_core.policy import load_policy
    return load_policy(policy_arg, domain)


def _summary(results, seconds: float) -> dict:
    succ = [r.success for r in results]
    rate, rate_ci = proportion_ci(int(sum(succ)), len(succ))
    ret, ret_ci = mean_ci([r.task_return for r in results])
    turns, turns_ci = mean_ci([r.turns for r in results])
    return {"dialogues": len(results), "success_rate": round(rate, 4), "success_rate_ci95": round(rate_ci, 4),
            "avg_reward": round(ret, 3), "avg_reward_ci95": round(ret_ci, 3), "avg_turns": round(turns, 3),
            "avg_turns_ci95": round(turns_ci, 3), "dialogues_per_s": round(len(results) / seconds, 1) if seconds else None}


def run_simulate(args: argparse.Namespace) -> int:
    domain = load_domain(args.domain)
    policy = _load(args.policy, domain)
    noise = _noise(args)
    params = {"profile": args.profile, "error_rate": args.error_rate, "nbest": args.nbest, "user": args.user,
              "error_model": args.error_model, **noise}
    t0 = time.perf_counter()
    results = evaluate(policy, domain, params, args.dialogues, [args.seed, 7], max_turns=30)
    out = {"domain": domain.key, "policy": args.policy, "user": args.user, "error_model": args.error_model,
           "error_rate": args.error_rate, "nbest": args.nbest, **noise, "seed": args.seed,
           **_summary(results, time.perf_counter() - t0),
           "appraisals_pos_per_dialogue": round(sum(r.appraisals_pos for r in results) / max(len(results), 1), 3),
           "appraisals_neg_per_dialogue": round(sum(r.appraisals_neg for r in results) / max(len(results), 1), 3)}
    _emit(out, args.json)
    return 0


def run_train(args: argparse.Namespace) -> int:
    from dm_core.policy import save_policy

    domain = load_domain(args.domain)
    cond = get_condition(args.condition, **_action_overrides(args))
    if args.covariance != "full":
        cond = cond.with_overrides(ktd={"covariance": args.covariance})
    agent = build_agent(cond, domain)
    policy = agent.policy
    noise = _noise(args)
    params = {"profile": args.profile, "error_rate": args.error_rate, "nbest": args.nbest, "user": args.user,
              "error_model": args.error_model, **noise}
    t0 = time.perf_counter()
    results = train(agent, domain, cond, params, args.dialogues, [args.seed, 11])
    seconds = time.perf_counter() - t0
    meta = {"domain": domain.key, "condition": cond.to_dict(), "dialogues": args.dialogues,
            "error_rate": args.error_rate, "nbest": args.nbest, "profile": args.profile, "user": args.user,
            "error_model": args.error_model, **({"appraisal_noise": noise} if noise else {}), "seed": args.seed,
            "code_version": code_version(), "command": "socialdm train " + _argv(args)}
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    save_policy(policy, args.out, meta=meta)
    last = results[-100:]
    out = {"out": args.out, "condition": cond.name, "policy_version": getattr(policy, "version", 0),
           "last_100": _summary(last, 0.0),
           "train_dialogues_per_s": round(len(results) / seconds, 1)}
    _emit(out, args.json)
    return 0


def run_experiment(args: argparse.Namespace) -> int:
    from dm_core.experiments.config import load_study
    from dm_core.experiments.runner import run_study

    study = load_study(args.config, seeds=args.seeds, dialogues=args.dialogues, **_action_overrides(args))
    out = Path(args.out or Path("runs") / study.name)
    summary = run_study(study, out, workers=args.workers, scheduler=args.scheduler)
    print(summary.read_text())
    print(f"wrote {summary} (and curves, dialogues.csv) for {len(study.units())} runs")
    if study.test_users:
        from dm_core.experiments.transfer import write_transfer
        print(f"wrote {write_transfer(study, out)}")
    return 0


def _action_overrides(args: argparse.Namespace) -> dict:
    """``--action-set`` and ``--scratch`` as condition overrides (only those given)."""
    out: dict = {}
    if getattr(args, "action_set", None):
        out["action_set"] = args.action_set
    if getattr(args, "scratch", False):
        out["scratch"] = True
    return out


def _noise(args: argparse.Namespace) -> dict:
    """The appraisal noise options given (``--p-flip``, ``--coverage``, ...), by their user-key names; checked."""
    noise = noise_params(vars(args))
    AppraisalConfig(**noise)
    return noise


def _argv(args: argparse.Namespace) -> str:
    extra = "".join([f" --action-set {args.action_set}" if getattr(args, "action_set", None) else "",
                     " --scratch" if getattr(args, "scratch", False) else "",
                     f" --covariance {args.covariance}" if getattr(args, "covariance", "full") != "full" else "",
                     *(f" --{k.replace('_', '-')} {v}" for k, v in _noise(args).items())])
    return (f"--domain {args.domain} --condition {args.condition} --dialogues {args.dialogues} "
            f"--error-rate {args.error_rate} --nbest {args.nbest} --profile {args.profile} --user {args.user} "
            f"--error-model {args.error_model} --seed {args.seed} "
            f"--out {args.out}{extra}")


def _emit(obj: dict, as_json: bool) -> None:
    if as_json:
        print(json.dumps(obj))
    else:
        for k, v in obj.items():
            print(f"{k}: {v}")


__all__ = ["run_simulate", "run_train", "run_experiment"]

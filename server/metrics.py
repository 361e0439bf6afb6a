"""Prometheus metrics of one app (its own registry, so several apps can live in one process)."""

from __future__ import annotations

from prometheus_client import CollectorRegistry, Counter, Histogram, generate_latest


class Metrics:
    def __init__(self) -> None:
        self.registry = CollectorRegistry()
        self.turns = Counter("socialdm_turns_total", "dialogue turns processed", ["condition"], registry=self.registry)
        self.latency = Histogram("socialdm_turn_latency_seconds", "time to process one turn", ["condition"],
                                 buckets=(0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0), registry=self.registry)
        self.sessions = Counter("socialdm_sessions_started_total", "sessions started", ["condition"], registry=self.registry)
        self.ended = Counter("socialdm_sessions_ended_total", "sessions ended", ["condition", "outcome"],
                             registry=self.registry)
        self.updates = Counter("socialdm_policy_updates_total", "policy log entries appended", ["condition", "accepted"],
                               registry=self.registry)
        self.appraisals = Counter("socialdm_appraisals_total", "appraisal clicks stored", ["late"], registry=self.registry)

    def render(self) -> bytes:
        return generate_latest(self.registry)

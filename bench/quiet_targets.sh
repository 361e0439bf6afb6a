#!/usr/bin/env bash
# Issue 13's speed targets in one run, each with a fresh server and database: one SQLite worker without pauses
# (3 runs), 200 participants pausing 2-6 s (2 runs), PostgreSQL with 2 workers (2 runs) and the in-process turn
# (2 runs). Prints bench/load.py's JSON lines and runs the code of the checkout it sits in. Run it on a quiet
# machine, from the repository's root:
#   bash bench/quiet_targets.sh [postgresql+psycopg://postgres@127.0.0.1:5432]
# The PostgreSQL runs drop and re-create the database t_bench on that server.
set -u
cd "$(dirname "$0")/.."
# this checkout's code, not the one the venv was installed from (an editable install points at one tree)
export PYTHONPATH="$PWD${PYTHONPATH:+:$PYTHONPATH}"
B=.venv/bin
PG=${1:-postgresql+psycopg://postgres@127.0.0.1:5432}
TMP=$(mktemp -d)
P=
start() {  # database URL, workers, port
  SOCIALDM_DATABASE_URL=$1 SOCIALDM_ADMIN_TOKEN=bench-token-xyz-123 SOCIALDM_RATE_LIMIT_PER_MINUTE=0 \
    $B/socialdm serve --port "$3" --workers "$2" > "$TMP/server-$3.log" 2>&1 &
  P=$!
  for _ in $(seq 120); do curl -sf "http://127.0.0.1:$3/healthz" >/dev/null && return; sleep 0.5; done
  echo "server on port $3 did not start; see $TMP/server-$3.log" >&2; exit 1
}
stop() { kill "$P"; wait "$P" 2>/dev/null; }
warm() { $B/python bench/load.py --url "http://127.0.0.1:$1" --clients 8 --dialogues 30 --max-seconds 30 --no-floor >/dev/null; }
echo "== $(date -u '+%F %H:%M') $(git rev-parse --short HEAD) load: $(cut -d' ' -f1-3 /proc/loadavg)"
for r in 1 2 3; do
  start "sqlite:///$TMP/load-$r.sqlite3" 1 8732; warm 8732
  echo "-- sqlite, 1 worker, 8 clients, no pauses, run $r"
  $B/python bench/load.py --url http://127.0.0.1:8732 --server-pid "$P" --clients 8 --dialogues 300 --max-seconds 45 --no-floor
  stop
done
for r in 1 2; do
  start "sqlite:///$TMP/pause-$r.sqlite3" 1 8732; warm 8732
  echo "-- sqlite, 1 worker, 200 participants pausing 2-6 s, run $r"
  $B/python bench/load.py --url http://127.0.0.1:8732 --server-pid "$P" --clients 200 --dialogues 400 --pause 4 --max-seconds 50
  stop
done
for r in 1 2; do
  psql -q "postgresql:${PG#postgresql+psycopg:}/postgres" -c "drop database if exists t_bench" -c "create database t_bench" >/dev/null
  start "$PG/t_bench" 2 8733; warm 8733
  echo "-- postgresql, 2 workers, 8 clients, no pauses, run $r"
  $B/python bench/load.py --url http://127.0.0.1:8733 --clients 8 --dialogues 300 --max-seconds 45 --no-floor
  stop; sleep 1
done
for r in 1 2; do
  echo "-- in process, 1 client thread, run $r"
  $B/python bench/load.py --in-process "sqlite:///$TMP/ip-$r.sqlite3" --clients 1 --dialogues 120 --max-seconds 40
done
echo "== end $(date -u '+%H:%M') load: $(cut -d' ' -f1-3 /proc/loadavg)"
rm -rf "$TMP"

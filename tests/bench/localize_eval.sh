#!/usr/bin/env bash
# Accuracy and speed of the 3D localization job on a simulated orchard: starts orchardd on a
# temp data dir, uploads every session of SIM_DIR (orchard-sim output) with --wait, exports,
# and scores the export with `orchard eval` against SIM_DIR/ground_truth.json.
# Usage: tests/bench/localize_eval.sh BUILD_DIR SIM_DIR [--param key=value ...]
# Prints per session: job wall time, bag duration, per-stage seconds, peak RSS of orchardd,
# then the eval table. Set KEEP=DIR to keep the export and eval JSON in DIR, TREES=FILE to
# import a tree layout (e.g. SIM_DIR/trees_latlon.csv) before the uploads, KEEP_DB=1 to keep
# the SQLite database (fruits with their observations) in KEEP too. KEEP also gets orchardd's log.
set -euo pipefail
build="$(cd "$1" && pwd)"; shift
sim="$(cd "$1" && pwd)"; shift
bin="$build/bin"
work="$(mktemp -d /tmp/orchard-loc-XXXXXX)"
trap 'kill -TERM $pid 2>/dev/null || true; wait 2>/dev/null || true; rm -rf "$work"' EXIT

"$bin/orchardd" --data-dir "$work/data" --grpc-addr 127.0.0.1:0 --http-addr 127.0.0.1:0 \
  >"$work/out" 2>"$work/log" &
pid=$!
for _ in $(seq 100); do grep -q "http listening" "$work/out" 2>/dev/null && break; sleep 0.1; done
export ORCHARD_SERVER=$(sed -n 's/^grpc listening on //p' "$work/out")
export ORCHARD_TOKEN=$(cat "$work/data/admin.token")

if [ -n "${TREES:-}" ]; then "$bin/orchard" trees import --orchard sim "$TREES" >/dev/null; fi
peak_kb=0
for bag in "$sim"/session_*.bag; do
  name=$(basename "$bag" .bag)
  date=${name##*_}
  t0=$(date +%s.%N)
  "$bin/orchard" --json upload "$bag" --orchard sim --date "$date" --wait "$@" \
    >"$work/$name.json" 2>"$work/$name.err" &
  up=$!
  while kill -0 $up 2>/dev/null; do
    rss=$(awk '/VmHWM/ {print $2}' /proc/$pid/status)
    [ "$rss" -gt "$peak_kb" ] && peak_kb=$rss
    sleep 0.5
  done
  wait $up || { echo "upload of $name failed:"; cat "$work/$name.err"; exit 1; }
  t1=$(date +%s.%N)
  job=$(sed -n 's/.*"job": *"\([^"]*\)".*/\1/p' "$work/$name.json" | head -1)
  "$bin/orchard" --json jobs show "$job" >"$work/$name.job.json"
  /usr/bin/python3 - "$work/$name.job.json" "$t0" "$t1" <<'PY'
import json, sys
job = json.load(open(sys.argv[1]))
job = job.get("job", job)
r = job.get("result", {})
st = r.get("stage_seconds", {})
# Sub-stages ("stream.fuse", "corrected.stream.fuse") are parts of their stream stage.
wall = sum(v for k, v in st.items() if not k.startswith(("stream.", "corrected.stream.")))
dur = r.get("duration_s", 0)
loc = r.get("localization", {})
print(f"{job.get('name', job.get('id', ''))}: state {job.get('state')}, job {wall:.1f} s for "
      f"{dur:.1f} s of bag ({wall / dur if dur else 0:.2f} x real time), fruits {r.get('fruit_count')}")
print("  stages: " + ", ".join(f"{k} {v:.1f}" for k, v in st.items()))
print("  " + loc.get("report", ""))
print(f"  trees: {loc.get('tree_source')}; {r.get('georeference', {}).get('report', '')}")
PY
done
echo "orchardd peak RSS: $((peak_kb / 1024)) MiB"
"$bin/orchard" export --orchard sim --format json --out "$work/export.json" >/dev/null
"$bin/orchard" eval --truth "$sim/ground_truth.json" --export "$work/export.json"
if [ -n "${KEEP:-}" ]; then
  mkdir -p "$KEEP"
  cp "$work/export.json" "$KEEP/"
  "$bin/orchard" --json eval --truth "$sim/ground_truth.json" --export "$work/export.json" >"$KEEP/eval.json"
  cp "$work"/*.job.json "$KEEP/" 2>/dev/null || true
  cp "$work/log" "$KEEP/orchardd.log"
  if [ -n "${KEEP_DB:-}" ]; then cp "$work/data"/orchard.db* "$KEEP/"; fi
fi

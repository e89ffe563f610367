#!/usr/bin/env bash
# make demo: simulate a small orchard, start orchardd on a fresh data dir
# (embedded SQLite), upload every session with the CLI, wait for the jobs,
# print counts and the dashboard URL. The server keeps running until Ctrl-C.
set -euo pipefail
build="${1:-build}"
bin="$(cd "$build/bin" && pwd)"
work="${DEMO_DIR:-$(pwd)/demo-data}"
rm -rf "$work"
mkdir -p "$work"

echo "== simulating the 'tiny' orchard (2 sessions) into $work/sim"
"$bin/orchard-sim" --scenario tiny --seed 1 --out "$work/sim" --quiet
first_bag=$(ls "$work"/sim/session_*.bag | head -1)
echo "== what $(basename "$first_bag") holds (orchard inspect, local)"
"$bin/orchard" inspect "$first_bag"

echo "== starting orchardd (data dir $work/server)"
"$bin/orchardd" --data-dir "$work/server" --grpc-addr 127.0.0.1:0 --http-addr 127.0.0.1:0 \
  >"$work/orchardd.out" 2>"$work/orchardd.log" &
pid=$!
trap 'kill -TERM $pid 2>/dev/null; wait $pid 2>/dev/null || true' EXIT
for _ in $(seq 100); do
  grep -q "http listening on" "$work/orchardd.out" 2>/dev/null && break
  kill -0 $pid 2>/dev/null || { cat "$work/orchardd.log"; exit 1; }
  sleep 0.1
done
grpc=$(sed -n 's/^grpc listening on //p' "$work/orchardd.out")
http=$(sed -n 's/^http listening on //p' "$work/orchardd.out")
export ORCHARD_SERVER="$grpc"
export ORCHARD_TOKEN="$(cat "$work/server/admin.token")"
orchard="$bin/orchard"

echo "== importing the tree layout (trees.csv, in the first session's map frame)"
"$orchard" trees import --orchard demo "$work/sim/trees.csv"

for bag in "$work"/sim/session_*.bag; do
  name=$(basename "$bag" .bag)
  date=${name##*_}
  echo "== uploading $(basename "$bag") (session date $date)"
  "$orchard" upload "$bag" --orchard demo --date "$date" --row R1 --wait
done

echo "== sessions"
"$orchard" sessions list --orchard demo
echo "== jobs"
"$orchard" jobs list
echo "== fruit counts and mean sizes per tree"
"$orchard" counts --orchard demo --by tree
"$orchard" export --orchard demo --format json --out "$work/export.json"
echo "== export written to $work/export.json"
echo "== accuracy against the simulator's ground truth (orchard eval)"
"$orchard" eval --truth "$work/sim/ground_truth.json" --export "$work/export.json"
echo
echo "Dashboard: http://$http/#token=$ORCHARD_TOKEN"
echo "gRPC: $grpc   (export ORCHARD_SERVER=$grpc ORCHARD_TOKEN=\$(cat $work/server/admin.token))"
if [ -t 0 ] && [ -z "${CI:-}" ]; then
  echo "orchardd keeps running; press Ctrl-C to stop it."
  wait $pid
fi

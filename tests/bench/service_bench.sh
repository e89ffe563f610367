#!/usr/bin/env bash
# Service benchmarks: upload throughput over loopback (gRPC via the CLI, REST via
# one tus PATCH) against a plain copy of the same file in the same run, and CLI
# query latency. Usage: tests/bench/service_bench.sh [BUILD_DIR] [SIZE_MIB]
set -euo pipefail
build="$(cd "${1:-build}" && pwd)"
size_mib="${2:-1024}"
bin="$build/bin"
work="$(mktemp -d /tmp/orchard-bench-XXXXXX)"
trap 'kill -TERM $pid 2>/dev/null || true; wait 2>/dev/null || true; rm -rf "$work"' EXIT

now() { date +%s.%N; }
mbps() { awk -v b="$1" -v s="$2" 'BEGIN { printf "%.0f", b / 1e6 / s }'; }

head -c $((size_mib << 20)) /dev/urandom > "$work/file.bin"
bytes=$(stat -c %s "$work/file.bin")
sync

t0=$(now); cp "$work/file.bin" "$work/copy.bin"; sync; t1=$(now)
copy_s=$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')
rm -f "$work/copy.bin"

"$bin/orchardd" --data-dir "$work/data" --grpc-addr 127.0.0.1:0 --http-addr 127.0.0.1:0 \
  >"$work/out" 2>"$work/log" &
pid=$!
for _ in $(seq 100); do grep -q "http listening" "$work/out" 2>/dev/null && break; sleep 0.1; done
export ORCHARD_SERVER=$(sed -n 's/^grpc listening on //p' "$work/out")
http=$(sed -n 's/^http listening on //p' "$work/out")
export ORCHARD_TOKEN=$(cat "$work/data/admin.token")

sha=$(sha256sum "$work/file.bin" | cut -d' ' -f1)
t0=$(now)
"$bin/orchard" upload "$work/file.bin" --orchard bench --date 2024-06-12 2>"$work/upload.err" >/dev/null
t1=$(now)
grpc_total_s=$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')
grpc_line=$(grep -o 'in [0-9.]* s ([0-9.]* MB/s)' "$work/upload.err" | tail -1)

# REST: a second copy of the content with one byte changed (a new bag, no dedupe).
printf 'X' | dd of="$work/file.bin" bs=1 count=1 conv=notrunc status=none
sha2=$(sha256sum "$work/file.bin" | cut -d' ' -f1)
auth="Authorization: Bearer $ORCHARD_TOKEN"
loc=$(curl -s -D - -o /dev/null -H "$auth" -H 'Content-Type: application/json' \
  -d "{\"orchard\":\"bench\",\"file_name\":\"f2.bin\",\"size_bytes\":$bytes,\"sha256\":\"$sha2\"}" \
  "http://$http/v1/uploads" | tr -d '\r' | sed -n 's/^[Ll]ocation: //p')
t0=$(now)
code=$(curl -s -o /dev/null -w '%{http_code}' -X PATCH -H "$auth" -H 'Upload-Offset: 0' \
  -H 'Content-Type: application/offset+octet-stream' -H 'Expect:' -T "$work/file.bin" "http://$http$loc")
t1=$(now)
rest_s=$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')

latency() {
  local n=30 i t0 t1
  : >"$work/lat"
  for i in $(seq $n); do
    t0=$(now); "$bin/orchard" "$@" >/dev/null; t1=$(now)
    awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f\n", (b - a) * 1000 }' >>"$work/lat"
  done
  sort -n "$work/lat" | awk '{ v[NR] = $1 } END { printf "median %.1f ms, p95 %.1f ms (n=%d)", v[int(NR/2)+1], v[int(NR*0.95)], NR }'
}

echo "machine: $(nproc) cores, $(awk '/MemTotal/ { printf "%.0f GiB", $2/1048576 }' /proc/meminfo), $(uname -r)"
echo "file: $bytes bytes ($size_mib MiB, random)"
echo "plain copy (cp + sync):           $(mbps "$bytes" "$copy_s") MB/s"
echo "gRPC upload (orchard upload):     ${grpc_line:-n/a}; whole command incl. SHA-256 $(mbps "$bytes" "$grpc_total_s") MB/s"
echo "REST upload (one tus PATCH, $code): $(mbps "$bytes" "$rest_s") MB/s"
echo "orchard sessions list:            $(latency sessions list --orchard bench)"
echo "orchard counts --by tree:         $(latency counts --orchard bench --by tree)"
echo "orchard jobs list:                $(latency jobs list)"

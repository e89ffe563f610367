# Shared helpers of the REST and dashboard end-to-end tests (sourced, bash).
# start_orchardd BIN starts a server on a fresh data dir with ports picked by
# the OS and sets HTTP (host:port), TOKEN (the admin token) and SERVER_PID; the
# EXIT trap stops it and removes the work dir.

WORK="$(mktemp -d "${TMPDIR:-/tmp}/orchard-e2e.XXXXXX")"
SERVER_PID=""
HTTP=""
TOKEN=""

cleanup() {
  if [[ -n "$SERVER_PID" ]] && kill -0 "$SERVER_PID" 2>/dev/null; then
    kill -TERM "$SERVER_PID" 2>/dev/null || true
    for _ in $(seq 1 100); do kill -0 "$SERVER_PID" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$SERVER_PID" 2>/dev/null || true
    wait "$SERVER_PID" 2>/dev/null || true
  fi
  rm -rf "$WORK"
}
trap cleanup EXIT

FAILURES=0
fail() {
  echo "FAIL: $*" >&2
  FAILURES=$((FAILURES + 1))
}
die() {
  echo "FATAL: $*" >&2
  if [[ -f "$WORK/stderr.log" ]]; then
    echo "--- orchardd stderr (tail) ---" >&2
    tail -n 30 "$WORK/stderr.log" >&2
  fi
  exit 1
}
pass() { echo "ok: $*"; }

expect_eq() {  # ACTUAL EXPECTED WHAT
  if [[ "$1" == "$2" ]]; then pass "$3"; else fail "$3: got '$1', want '$2'"; fi
}
expect_contains() {  # HAYSTACK NEEDLE WHAT
  if [[ "$1" == *"$2"* ]]; then pass "$3"; else fail "$3: '$2' not in '${1:0:300}'"; fi
}

start_orchardd() {
  local bin="$1"
  [[ -x "$bin" ]] || die "no orchardd at $bin"
  mkdir -p "$WORK/data"
  "$bin" --data-dir "$WORK/data" --grpc-addr 127.0.0.1:0 --http-addr 127.0.0.1:0 \
    >"$WORK/stdout.log" 2>"$WORK/stderr.log" &
  SERVER_PID=$!
  for _ in $(seq 1 600); do
    HTTP="$(sed -n 's/^http listening on \([^ ]*\)$/\1/p' "$WORK/stdout.log" | head -n 1)"
    [[ -n "$HTTP" ]] && break
    kill -0 "$SERVER_PID" 2>/dev/null || die "orchardd exited before listening"
    sleep 0.1
  done
  [[ -n "$HTTP" ]] || die "orchardd printed no 'http listening on' line"
  [[ -s "$WORK/data/admin.token" ]] || die "no $WORK/data/admin.token"
  TOKEN="$(tr -d '[:space:]' <"$WORK/data/admin.token")"
  for _ in $(seq 1 300); do
    [[ "$(curl -s -o /dev/null -w '%{http_code}' "http://$HTTP/readyz")" == 200 ]] && return 0
    sleep 0.1
  done
  die "/readyz never answered 200"
}

# http METHOD PATH [curl args...]: the status code on stdout; the body in
# $WORK/body, the response headers in $WORK/headers.
http() {
  local method="$1" path="$2"
  shift 2
  local how=(-X "$method")
  [[ "$method" == HEAD ]] && how=(--head)
  curl -sS -o "$WORK/body" -D "$WORK/headers" -w '%{http_code}' "${how[@]}" "$@" \
    "http://$HTTP$path"
}
auth() { echo "Authorization: Bearer $TOKEN"; }
body() { cat "$WORK/body"; }
# header NAME: a response header's value of the last http call.
header() {
  tr -d '\r' <"$WORK/headers" | awk -v name="$(echo "$1" | tr '[:upper:]' '[:lower:]')" \
    'BEGIN { FS = ": " } tolower($1) == name { sub(/^[^:]*: /, ""); print; exit }'
}
# json EXPR [FILE]: a Python expression over the JSON document `d`.
json() {
  /usr/bin/python3 -c 'import json, sys; d = json.load(open(sys.argv[2])); print(eval(sys.argv[1]))' \
    "$1" "${2:-$WORK/body}"
}

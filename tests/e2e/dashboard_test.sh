#!/usr/bin/env bash
# The dashboard in headless Chromium against a real orchardd: an orchard
# created over REST must appear in the rendered DOM (token via #token=...).
# Usage: dashboard_test.sh PATH/TO/orchardd [CHROMIUM]
set -uo pipefail
source "$(dirname "$0")/lib.sh"
CHROMIUM="${2:-chromium}"
command -v "$CHROMIUM" >/dev/null || { echo "no $CHROMIUM (make deps installs it)"; exit 1; }
command -v curl >/dev/null || { echo "curl missing (make deps installs it)"; exit 1; }

start_orchardd "$1"
ORCHARD="dash-$RANDOM"
expect_eq "$(http POST /v1/orchards -H "$(auth)" -d "{\"name\":\"$ORCHARD\"}")" 200 "create orchard"

dump_dom() {  # URL
  timeout 90 "$CHROMIUM" --headless --no-sandbox --disable-gpu --disable-background-networking \
    --disable-component-update --disable-sync --no-first-run --disable-dev-shm-usage \
    --user-data-dir="$WORK/chromium" --virtual-time-budget=5000 --dump-dom "$1" \
    2>"$WORK/chromium.log"
}

DOM="$(dump_dom "http://$HTTP/#token=$TOKEN")"
[[ -n "$DOM" ]] || { tail -n 20 "$WORK/chromium.log" >&2; die "chromium dumped no DOM"; }
expect_contains "$DOM" "data-orchard=\"$ORCHARD\"" "the orchard is a row of the orchards table"
expect_contains "$DOM" ">ready<" "the server state badge says ready"
if [[ "$DOM" == *"$TOKEN"* ]]; then fail "the token is visible in the DOM"; else pass "token not in the DOM"; fi

# Without a token the page asks for one and lists nothing.
rm -rf "$WORK/chromium"
DOM="$(dump_dom "http://$HTTP/")"
expect_contains "$DOM" "Paste an API token" "without a token the page asks for one"
if [[ "$DOM" == *"data-orchard=\"$ORCHARD\""* ]]; then fail "orchard shown without a token"; else pass "nothing listed without a token"; fi

if ((FAILURES > 0)); then
  echo "$FAILURES check(s) failed" >&2
  exit 1
fi
echo "dashboard end-to-end checks passed"

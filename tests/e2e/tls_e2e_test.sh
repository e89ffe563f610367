#!/usr/bin/env bash
# TLS by config: orchardd with --tls-cert/--tls-key serves HTTPS and gRPC over
# TLS; the CLI connects with --tls --ca-cert; plain-text clients are refused.
# Usage: tls_e2e_test.sh PATH/TO/orchardd PATH/TO/orchard
set -uo pipefail
source "$(dirname "$0")/lib.sh"
ORCHARDD="$1"
ORCHARD="$2"
command -v openssl >/dev/null || die "openssl missing (make deps installs it)"

openssl req -x509 -newkey rsa:2048 -nodes -days 2 -subj /CN=localhost \
  -addext "subjectAltName=DNS:localhost,IP:127.0.0.1" \
  -keyout "$WORK/key.pem" -out "$WORK/cert.pem" 2>"$WORK/openssl.log" || die "openssl failed"

mkdir -p "$WORK/data"
"$ORCHARDD" --data-dir "$WORK/data" --grpc-addr 127.0.0.1:0 --http-addr 127.0.0.1:0 \
  --tls-cert "$WORK/cert.pem" --tls-key "$WORK/key.pem" \
  >"$WORK/stdout.log" 2>"$WORK/stderr.log" &
SERVER_PID=$!
for _ in $(seq 1 300); do
  grep -q "http listening on" "$WORK/stdout.log" 2>/dev/null && break
  kill -0 "$SERVER_PID" 2>/dev/null || die "orchardd exited before listening"
  sleep 0.1
done
HTTP=$(sed -n 's/^http listening on //p' "$WORK/stdout.log")
GRPC=$(sed -n 's/^grpc listening on //p' "$WORK/stdout.log")
[[ -n "$HTTP" && -n "$GRPC" ]] || die "no listening lines"
TOKEN="$(tr -d '[:space:]' <"$WORK/data/admin.token")"

expect_eq "$(curl -s -o /dev/null -w '%{http_code}' --cacert "$WORK/cert.pem" "https://$HTTP/healthz")" \
  200 "HTTPS /healthz with the CA"
expect_eq "$(curl -s -o /dev/null -w '%{http_code}' --cacert "$WORK/cert.pem" \
  -H "Authorization: Bearer $TOKEN" "https://$HTTP/v1/orchards")" 200 "HTTPS /v1/orchards"
code=$(curl -s -o /dev/null -w '%{http_code}' "http://$HTTP/healthz")
[[ "$code" != 200 ]] && pass "plain HTTP refused ($code)" || fail "plain HTTP answered 200"
code=$(curl -s -o /dev/null -w '%{http_code}' "https://$HTTP/healthz")
[[ "$code" != 200 ]] && pass "HTTPS without the CA is not trusted" || fail "untrusted cert accepted"

out=$("$ORCHARD" --server "$GRPC" --token "$TOKEN" --tls --ca-cert "$WORK/cert.pem" --json \
  orchards list 2>"$WORK/cli.err")
rc=$?
expect_eq "$rc" 0 "CLI over gRPC+TLS (stderr: $(head -c 200 "$WORK/cli.err"))"
expect_contains "$out" "orchards" "CLI lists orchards over TLS"
"$ORCHARD" --server "$GRPC" --token "$TOKEN" --timeout 5 orchards list >/dev/null 2>&1
[[ $? -ne 0 ]] && pass "plain-text gRPC refused" || fail "plain-text gRPC accepted"

if ((FAILURES > 0)); then
  echo "$FAILURES check(s) failed" >&2
  exit 1
fi
echo "TLS end-to-end checks passed"

#!/usr/bin/env bash
# End-to-end test of the REST front end against a real orchardd:
# health, auth (401/WWW-Authenticate), JSON mapping errors, orchards, the
# tus-style resumable upload (POST, PATCH, HEAD, 409 on a wrong offset, 415),
# a session whose job is watched to its end over :watch, tree layouts, job
# parameters, OpenAPI, metrics.
# Usage: rest_e2e_test.sh PATH/TO/orchardd
set -uo pipefail
source "$(dirname "$0")/lib.sh"
command -v curl >/dev/null || { echo "curl missing (make deps installs it)"; exit 1; }

start_orchardd "$1"
echo "orchardd at $HTTP"

# --- health and auth -----------------------------------------------------------
expect_eq "$(http GET /healthz)" 200 "healthz"
expect_eq "$(json 'd["status"]')" ok "healthz body"
expect_eq "$(http GET /readyz)" 200 "readyz"
expect_eq "$(http GET /v1/orchards)" 401 "no token is 401"
expect_contains "$(header WWW-Authenticate)" Bearer "401 names the Bearer scheme"
expect_eq "$(json 'd["error"]["status"]')" UNAUTHENTICATED "401 body"
expect_eq "$(http GET /v1/orchards -H 'Authorization: Bearer wrong-token')" 401 "wrong token is 401"
expect_eq "$(http GET /v1/openapi.json)" 401 "openapi needs a token"
expect_eq "$(http GET /metrics)" 401 "metrics need a token"

# --- orchards and request mapping -------------------------------------------------
ORCHARD="e2e-$RANDOM"
expect_eq "$(http POST /v1/orchards -H "$(auth)" -H 'Content-Type: application/json' \
  -d "{\"name\":\"$ORCHARD\"}")" 200 "create orchard"
expect_eq "$(json 'd["orchard"]["name"]')" "$ORCHARD" "created orchard's name"
expect_eq "$(http POST /v1/orchards -H "$(auth)" -d "{\"name\":\"$ORCHARD\"}")" 409 \
  "second create is 409"
expect_eq "$(http POST /v1/orchards -H "$(auth)" -d "{\"name\":\"$ORCHARD\",\"allow_existing\":true}")" \
  200 "allow_existing"
expect_eq "$(http POST /v1/orchards -H "$(auth)" -d '{"nmae":"x"}')" 400 "typo in body is 400"
expect_contains "$(body)" nmae "the 400 names the field"
expect_eq "$(http GET /v1/orchards -H "$(auth)")" 200 "list orchards"
expect_contains "$(json '[o["name"] for o in d["orchards"]]')" "$ORCHARD" "list has the orchard"
expect_eq "$(http GET "/v1/orchards/$ORCHARD" -H "$(auth)")" 200 "get orchard"
expect_eq "$(json 'd["orchard"]["session_count"]')" 0 "primitive fields are printed"
expect_eq "$(http GET /v1/orchards/no-such-orchard -H "$(auth)")" 404 "unknown orchard is 404"
expect_eq "$(http GET '/v1/sessions?page_size=ten' -H "$(auth)")" 400 "bad number is 400"
expect_contains "$(body)" page_size "the 400 names page_size"
expect_eq "$(http GET '/v1/sessions?orchad=x' -H "$(auth)")" 400 "unknown query parameter"
expect_eq "$(http GET "/v1/jobs?state=JOB_STATE_FAILED&orchard=$ORCHARD" -H "$(auth)")" 200 \
  "enum query parameter"
expect_eq "$(http PUT /v1/orchards -H "$(auth)")" 405 "wrong method is 405"
expect_contains "$(header Allow)" GET "405 lists the allowed methods"
expect_eq "$(http GET /v1/nothing -H "$(auth)")" 404 "unknown route is 404"
expect_eq "$(http OPTIONS /v1/sessions/S1)" 204 "OPTIONS"
expect_eq "$(header Allow)" "DELETE, GET, HEAD" "OPTIONS lists the methods"

# --- tus-style upload ---------------------------------------------------------------
SIZE=$((3 * 1024 * 1024 + 123))
HALF=$((SIZE / 2))
head -c "$SIZE" /dev/urandom >"$WORK/file.bag"
head -c "$HALF" "$WORK/file.bag" >"$WORK/part1"
tail -c +"$((HALF + 1))" "$WORK/file.bag" >"$WORK/part2"
SHA="$(sha256sum "$WORK/file.bag" | cut -d' ' -f1)"
expect_eq "$(http POST /v1/uploads -H "$(auth)" -H 'Content-Type: application/json' \
  -d "{\"orchard\":\"$ORCHARD\",\"file_name\":\"file.bag\",\"size_bytes\":$SIZE,\"sha256\":\"$SHA\"}")" \
  201 "create upload"
LOCATION="$(header Location)"
expect_contains "$LOCATION" /v1/uploads/ "Location header"
expect_eq "$(header Upload-Offset)" 0 "fresh upload's offset"
expect_eq "$(header Upload-Length)" "$SIZE" "Upload-Length"
NAME="$(json 'd["upload"]["name"]')"
expect_eq "/v1/$NAME" "$LOCATION" "Location is /v1/ + the upload's name"

PATCH_TYPE='Content-Type: application/offset+octet-stream'
expect_eq "$(http PATCH "$LOCATION" -H "$(auth)" -H "$PATCH_TYPE" -H 'Upload-Offset: 0' \
  --data-binary @"$WORK/part1")" 204 "patch the first half"
expect_eq "$(header Upload-Offset)" "$HALF" "offset after the first half"
expect_eq "$(http HEAD "$LOCATION" -H "$(auth)")" 200 "HEAD the upload"
expect_eq "$(header Upload-Offset)" "$HALF" "HEAD tells the committed offset"
expect_eq "$(http PATCH "$LOCATION" -H "$(auth)" -H "$PATCH_TYPE" -H 'Upload-Offset: 0' \
  --data-binary @"$WORK/part2")" 409 "stale offset is 409"
expect_eq "$(http PATCH "$LOCATION" -H "$(auth)" -H "$PATCH_TYPE" -H 'Upload-Offset: 0' -H 'Expect:' \
  --data-binary @"$WORK/part2")" 409 "stale offset is 409 without Expect: 100-continue too"
expect_eq "$(http PATCH "$LOCATION" -H "$(auth)" -H 'Content-Type: application/json' \
  -H "Upload-Offset: $HALF" --data-binary @"$WORK/part2")" 415 "wrong content type is 415"
expect_eq "$(http PATCH "$LOCATION" -H "$(auth)" -H "$PATCH_TYPE" --data-binary @"$WORK/part2")" \
  400 "missing Upload-Offset is 400"
expect_eq "$(http PATCH "$LOCATION" -H "$(auth)" -H "$PATCH_TYPE" -H "Upload-Offset: $HALF" \
  --data-binary @"$WORK/part2")" 204 "patch the rest"
expect_eq "$(header Upload-Offset)" "$SIZE" "offset at the end"
expect_eq "$(http GET "$LOCATION" -H "$(auth)")" 200 "get the upload"
expect_eq "$(json 'd["complete"]')" True "upload complete"
expect_eq "$(http HEAD /v1/uploads/U999999 -H "$(auth)")" 404 "HEAD unknown upload"

# --- session, job, watch -------------------------------------------------------------
expect_eq "$(http POST /v1/sessions -H "$(auth)" \
  -d "{\"orchard\":\"$ORCHARD\",\"date\":\"2024-06-12\",\"uploads\":[\"$NAME\"]}")" 200 \
  "create session"
SESSION="$(json 'd["session"]["id"]')"
JOB="$(json 'd["job"]')"
[[ -n "$JOB" ]] || fail "create session returned no job"
expect_eq "$(http GET "/v1/sessions/$SESSION" -H "$(auth)")" 200 "get session"
expect_eq "$(http GET "/v1/sessions?orchard=$ORCHARD" -H "$(auth)")" 200 "list sessions"
expect_contains "$(json '[s["id"] for s in d["sessions"]]')" "$SESSION" "list has the session"
expect_eq "$(http GET "/v1/jobs/$JOB" -H "$(auth)")" 200 "get job"
# The watch stream ends by itself once the job is terminal (random bytes are
# no bag: the job fails with a message).
curl -sS -N --max-time 90 -H "$(auth)" "http://$HTTP/v1/jobs/$JOB:watch" >"$WORK/watch" \
  || fail "watch stream did not end cleanly"
LAST="$(tail -n 1 "$WORK/watch")"
echo "$LAST" >"$WORK/last.json"
expect_contains "SUCCEEDED FAILED CANCELLED" "$(json 'd["state"].replace("JOB_STATE_", "")' "$WORK/last.json")" \
  "watch ends in a terminal state"
expect_eq "$(json 'd["id"]' "$WORK/last.json")" "$JOB" "watch streams the job"
expect_eq "$(http GET "/v1/jobs/J999999:watch" -H "$(auth)")" 404 "watch unknown job is 404"
expect_eq "$(http GET "/v1/orchards/$ORCHARD/counts?group_by=COUNT_GROUP_BY_TREE" -H "$(auth)")" \
  200 "counts"
expect_eq "$(http GET "/v1/orchards/$ORCHARD/fruits?session=$SESSION&page_size=10" -H "$(auth)")" \
  200 "fruits"
expect_eq "$(http GET "/v1/orchards/$ORCHARD/export" -H "$(auth)")" 200 "export"

# --- tree layouts and job parameters ------------------------------------------------------
TREES="trees-$RANDOM"
expect_eq "$(http POST "/v1/orchards/$TREES/trees:import" -H "$(auth)" \
  -d '{"trees":[{"id":"T1","row":"R1","position":[1,2,0.5]},{"id":"T2","row":"R1","lat":46.5,"lon":11.1}],"replace":true}')" \
  200 "import trees (creates the orchard)"
expect_eq "$(json 'd["tree_count"]')" 2 "import answers the tree count"
expect_eq "$(http GET "/v1/orchards/$TREES/trees" -H "$(auth)")" 200 "list trees"
expect_eq "$(json '",".join(t["id"] + ":" + t["source"] for t in d["trees"])')" \
  "T1:imported,T2:imported" "listed trees"
expect_eq "$(json 'd["trees"][1]["has_latlon"]')" True "lat/lon tree"
expect_eq "$(http GET "/v1/orchards/$TREES" -H "$(auth)")" 200 "orchard created by the import"
expect_eq "$(json 'd["orchard"]["tree_count"]')" 2 "orchard tree_count"
expect_eq "$(http POST "/v1/orchards/$TREES/trees:import" -H "$(auth)" \
  -d '{"trees":[{"id":"T3","position":[3,3]}],"replace":true}')" 200 "re-import"
expect_eq "$(json 'd["tree_count"]')" 1 "re-import with replace replaces"
expect_eq "$(http POST "/v1/orchards/$TREES/trees:import" -H "$(auth)" -d '{"trees":[{"id":"T1"}]}')" \
  400 "a tree without position is 400"
expect_contains "$(body)" "trees[0] (T1)" "the 400 names the tree"
expect_eq "$(http GET /v1/orchards/no-such-orchard/trees -H "$(auth)")" 404 "trees of an unknown orchard"
expect_eq "$(http POST /v1/sessions -H "$(auth)" \
  -d "{\"orchard\":\"$TREES\",\"date\":\"2024-06-12\",\"uploads\":[\"uploads/U999999\"],\"parameters\":\"fast\"}")" \
  400 "non-object parameters are 400"
expect_eq "$(http POST /v1/sessions -H "$(auth)" \
  -d "{\"orchard\":\"$TREES\",\"date\":\"2024-06-12\",\"uploads\":[\"uploads/U999999\"],\"parameters\":{\"a\":{\"b\":1}}}")" \
  400 "nested parameters are 400"
expect_contains "$(body)" "parameter 'a' holds an object" "the 400 names the parameter"

# --- tokens and scope --------------------------------------------------------------------
expect_eq "$(http POST /v1/tokens -H "$(auth)" \
  -d '{"name":"viewer","role":"ROLE_VIEWER","orchard":"other-orchard"}')" 200 "create token"
VIEWER="$(json 'd["secret"]')"
TOKEN_ID="$(json 'd["token"]["id"]')"
expect_eq "$(http GET "/v1/orchards/$ORCHARD" -H "Authorization: Bearer $VIEWER")" 403 \
  "out-of-scope orchard is 403"
expect_eq "$(http POST /v1/orchards -H "Authorization: Bearer $VIEWER" -d '{"name":"other-orchard"}')" \
  403 "viewer cannot create"
expect_eq "$(http POST /v1/orchards/other-orchard/trees:import -H "Authorization: Bearer $VIEWER" \
  -d '{"trees":[{"id":"T1","position":[1,2]}]}')" 403 "viewer cannot import trees"
expect_eq "$(http GET /v1/tokens -H "$(auth)")" 200 "list tokens"
expect_eq "$(http DELETE "/v1/tokens/$TOKEN_ID" -H "$(auth)")" 200 "delete token"
expect_eq "$(http GET /v1/orchards -H "Authorization: Bearer $VIEWER")" 401 "deleted token is 401"

# --- documents ---------------------------------------------------------------------------
expect_eq "$(http GET /v1/openapi.json -H "$(auth)")" 200 "openapi"
expect_eq "$(json 'd["openapi"]')" 3.0.3 "openapi version"
expect_contains "$(json 'sorted(d["paths"].keys())')" "/v1/uploads/{id}" "openapi paths"
expect_eq "$(http GET /metrics -H "$(auth)")" 200 "metrics"
expect_contains "$(body)" 'orchard_requests_total{code="200",frontend="rest",method="GET /v1/orchards"}' \
  "metrics count REST requests by route"
expect_contains "$(body)" 'orchard_upload_bytes_total{frontend="rest"}' "metrics count upload bytes"
expect_eq "$(http GET / )" 200 "dashboard index"
expect_contains "$(header Content-Security-Policy)" "default-src 'self'" "dashboard CSP"
expect_eq "$(http GET /web/app.js)" 200 "dashboard script"

if ((FAILURES > 0)); then
  echo "$FAILURES check(s) failed" >&2
  exit 1
fi
echo "all REST end-to-end checks passed"

#!/usr/bin/python3
"""Orchard4D example client over REST/JSON (Python standard library only).

Uploads bags with the server's tus-style resumable upload, creates a session,
follows its job and reads fruit counts. Usable as a module::

    from orchard_client import OrchardClient
    client = OrchardClient("http://127.0.0.1:8080", token)
    upload = client.upload_file("session.bag", orchard="north")
    created = client.create_session("north", "2024-06-12", [upload["name"]])
    job = client.wait_job(created["job"])

and as a script::

    orchard_client.py --url http://127.0.0.1:8080 upload session.bag \\
        --orchard north --date 2024-06-12 --wait
    orchard_client.py counts --orchard north --by tree

The token comes from --token, else ORCHARD_TOKEN, else ~/.config/orchard/token.
Messages use protobuf's JSON mapping (field names as in the .proto files,
64-bit integers as strings, enums by name).
"""

import argparse
import hashlib
import json
import os
import sys
import time
import urllib.error
import urllib.parse
import urllib.request

DEFAULT_URL = "http://127.0.0.1:8080"
CHUNK_BYTES = 8 << 20
TERMINAL_JOB_STATES = ("JOB_STATE_SUCCEEDED", "JOB_STATE_FAILED", "JOB_STATE_CANCELLED")
COUNT_GROUPS = {
    "session": "COUNT_GROUP_BY_SESSION",
    "row": "COUNT_GROUP_BY_ROW",
    "tree": "COUNT_GROUP_BY_TREE",
}


class OrchardError(Exception):
    """A request the server refused (or could not be sent)."""

    def __init__(self, message, http_status=None, code=None):
        super().__init__(message)
        self.http_status = http_status
        self.code = code

    def __str__(self):
        what = self.args[0]
        if self.code:
            return "%s (%s, HTTP %s)" % (what, self.code, self.http_status)
        if self.http_status:
            return "%s (HTTP %s)" % (what, self.http_status)
        return what


def resolve_token(explicit=None):
    """--token, then ORCHARD_TOKEN, then ~/.config/orchard/token."""
    if explicit:
        return explicit.strip()
    env = os.environ.get("ORCHARD_TOKEN", "").strip()
    if env:
        return env
    path = os.path.join(os.path.expanduser("~"), ".config", "orchard", "token")
    try:
        with open(path, encoding="utf-8") as f:
            return f.readline().strip()
    except OSError:
        return ""


def sha256_file(path, block=1 << 20):
    """Hex SHA-256 of a file, read in blocks (never whole)."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        while True:
            data = f.read(block)
            if not data:
                break
            digest.update(data)
    return digest.hexdigest()


def _int(value):
    """protobuf JSON writes int64 as a string."""
    return int(value) if value not in (None, "") else 0


class OrchardClient:
    """A small client for orchardd's REST API (/v1/...)."""

    def __init__(self, base_url=DEFAULT_URL, token="", timeout=30.0):
        self.base_url = base_url.rstrip("/")
        self.token = token
        self.timeout = timeout

    # -- transport -------------------------------------------------------
    def _request(self, method, path, body=None, headers=None, raw=None):
        """Returns (status, response headers, parsed JSON body or None)."""
        url = self.base_url + path
        all_headers = {"Accept": "application/json"}
        if self.token:
            all_headers["Authorization"] = "Bearer " + self.token
        data = None
        if raw is not None:
            data = raw
        elif body is not None:
            data = json.dumps(body).encode("utf-8")
            all_headers["Content-Type"] = "application/json"
        all_headers.update(headers or {})
        request = urllib.request.Request(url, data=data, method=method, headers=all_headers)
        try:
            with urllib.request.urlopen(request, timeout=self.timeout) as response:
                payload = response.read()
                parsed = json.loads(payload) if payload else None
                return response.status, response.headers, parsed
        except urllib.error.HTTPError as e:
            raise self._error(method, path, e) from None
        except urllib.error.URLError as e:
            raise OrchardError("cannot reach orchardd at %s: %s" % (self.base_url, e.reason))
        except (ConnectionError, TimeoutError) as e:
            raise OrchardError("%s %s: connection lost: %s" % (method, path, e))

    @staticmethod
    def _error(method, path, http_error):
        message, code = http_error.reason, None
        try:
            body = json.loads(http_error.read() or b"{}")
            error = body.get("error", {})
            message = error.get("message") or message
            code = error.get("status")
        except (ValueError, AttributeError):
            pass
        return OrchardError("%s %s: %s" % (method, path, message), http_error.code, code)

    def get(self, path, query=None):
        if query:
            path += "?" + urllib.parse.urlencode(query)
        return self._request("GET", path)[2]

    def post(self, path, body):
        return self._request("POST", path, body=body)[2]

    # -- resources -------------------------------------------------------
    def list_orchards(self):
        return self.get("/v1/orchards").get("orchards", [])

    def create_orchard(self, name):
        return self.post("/v1/orchards", {"name": name, "allow_existing": True})["orchard"]

    def create_upload(self, orchard, path, sha256=None):
        """POST /v1/uploads: returns (Location path, Upload message)."""
        body = {
            "orchard": orchard,
            "file_name": os.path.basename(path),
            "size_bytes": os.path.getsize(path),
            "sha256": sha256 or sha256_file(path),
        }
        _, headers, created = self._request("POST", "/v1/uploads", body=body)
        location = headers.get("Location") or "/v1/" + created["upload"]["name"]
        return urllib.parse.urlparse(location).path, created["upload"]

    def upload_offset(self, location):
        """HEAD the upload: the committed offset (tus Upload-Offset)."""
        _, headers, _ = self._request("HEAD", location)
        return int(headers.get("Upload-Offset", "0"))

    def upload_file(self, path, orchard, chunk_bytes=CHUNK_BYTES, retries=5, progress=None):
        """Uploads (or resumes) one file; returns the complete Upload message."""
        size = os.path.getsize(path)
        location, upload = self.create_upload(orchard, path)
        if upload.get("complete"):
            return upload
        offset = _int(upload.get("committed_size"))
        failures = 0
        pending = True  # An empty file still needs its one (empty) PATCH.
        with open(path, "rb") as f:
            while pending:
                f.seek(offset)
                chunk = f.read(min(chunk_bytes, size - offset))
                try:
                    _, headers, _ = self._request(
                        "PATCH", location, raw=chunk,
                        headers={"Upload-Offset": str(offset),
                                 "Content-Type": "application/offset+octet-stream"})
                except OrchardError as e:
                    # 409: our offset is stale; no status: the connection
                    # broke. Either way ask for the offset and go on.
                    if e.http_status not in (None, 409, 499, 500, 502, 503, 504):
                        raise
                    failures += 1
                    if failures > retries:
                        raise
                    time.sleep(min(0.5 * 2 ** failures, 8.0))
                    offset = self.upload_offset(location)
                    pending = offset < size or size == 0
                    continue
                offset = int(headers.get("Upload-Offset", offset + len(chunk)))
                failures = 0
                pending = offset < size
                if progress:
                    progress(offset, size)
        status = self.get(location)
        if not status.get("complete"):
            raise OrchardError("upload %s ended incomplete at %s of %d bytes"
                               % (location, status.get("committed_size"), size))
        return status.get("upload", status)

    def create_session(self, orchard, date, uploads, row=""):
        return self.post("/v1/sessions",
                         {"orchard": orchard, "date": date, "row": row, "uploads": uploads})

    def get_job(self, job_id):
        return self.get("/v1/jobs/" + urllib.parse.quote(job_id, safe=""))["job"]

    def wait_job(self, job_id, poll_s=0.5, timeout_s=3600.0, on_change=None):
        """Polls GET /v1/jobs/{id} until the job is terminal; returns it."""
        deadline = time.monotonic() + timeout_s
        last = None
        while True:
            job = self.get_job(job_id)
            key = (job.get("state"), job.get("progress", {}).get("stage"))
            if on_change and key != last:
                on_change(job)
            last = key
            if job.get("state") in TERMINAL_JOB_STATES:
                return job
            if time.monotonic() > deadline:
                raise OrchardError("job %s still %s after %.0f s"
                                   % (job_id, job.get("state"), timeout_s))
            time.sleep(poll_s)

    def counts(self, orchard, group_by="tree", session=""):
        query = {"group_by": COUNT_GROUPS.get(group_by, group_by)}
        if session:
            query["session"] = session
        return self.get("/v1/orchards/%s/counts" % urllib.parse.quote(orchard, safe=""), query)

    def export(self, orchard):
        return self.get("/v1/orchards/%s/export" % urllib.parse.quote(orchard, safe=""))


# -- script --------------------------------------------------------------
def _progress_printer(name):
    start = time.monotonic()

    def show(done, total):
        seconds = max(time.monotonic() - start, 1e-6)
        percent = 100.0 * done / total if total else 100.0
        sys.stderr.write("\r%s %5.1f%% %.1f/%.1f MB %.1f MB/s "
                         % (name, percent, done / 1e6, total / 1e6, done / 1e6 / seconds))
        if done >= total:
            sys.stderr.write("\n")
        sys.stderr.flush()

    return show


def _job_printer(job):
    progress = job.get("progress", {})
    sys.stderr.write("job %s: %s %s %.0f%%\n" % (
        job.get("id"), job.get("state", "").replace("JOB_STATE_", "").lower(),
        progress.get("stage", ""), 100.0 * float(progress.get("fraction", 0))))


def _cmd_upload(client, args):
    names = []
    for path in args.bags:
        upload = client.upload_file(path, args.orchard,
                                    progress=_progress_printer(os.path.basename(path)))
        names.append(upload["name"])
    created = client.create_session(args.orchard, args.date, names, row=args.row)
    result = {"session": created["session"]["id"], "job": created["job"]}
    status = 0
    if args.wait:
        job = client.wait_job(created["job"], on_change=_job_printer)
        result["state"] = job["state"].replace("JOB_STATE_", "").lower()
        if job["state"] != "JOB_STATE_SUCCEEDED":
            result["error"] = job.get("error", {}).get("message", "")
            sys.stderr.write("orchard_client: error: job %s %s: %s\n"
                             % (job["id"], result["state"], result["error"]))
            status = 1
    print(json.dumps(result))
    return status


def _cmd_job(client, args):
    print(json.dumps(client.get_job(args.id), indent=2))
    return 0


def _cmd_counts(client, args):
    print(json.dumps(client.counts(args.orchard, args.by, args.session), indent=2))
    return 0


def _cmd_orchards(client, args):
    print(json.dumps(client.list_orchards(), indent=2))
    return 0


def _cmd_export(client, args):
    print(json.dumps(client.export(args.orchard), indent=2))
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(description="Orchard4D REST example client")
    parser.add_argument("--url", default=os.environ.get("ORCHARD_URL", DEFAULT_URL),
                        help="orchardd HTTP address (default: ORCHARD_URL or %s)" % DEFAULT_URL)
    parser.add_argument("--token", help="API token (default: ORCHARD_TOKEN, "
                                        "then ~/.config/orchard/token)")
    parser.add_argument("--timeout", type=float, default=60.0, help="per-request seconds")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("upload", help="upload bags as one session")
    p.add_argument("bags", nargs="+")
    p.add_argument("--orchard", required=True)
    p.add_argument("--date", required=True, help="YYYY-MM-DD")
    p.add_argument("--row", default="")
    p.add_argument("--wait", action="store_true", help="follow the job to its end")
    p.set_defaults(run=_cmd_upload)

    p = sub.add_parser("job", help="show one job")
    p.add_argument("id")
    p.set_defaults(run=_cmd_job)

    p = sub.add_parser("counts", help="fruit counts")
    p.add_argument("--orchard", required=True)
    p.add_argument("--by", choices=sorted(COUNT_GROUPS), default="tree")
    p.add_argument("--session", default="")
    p.set_defaults(run=_cmd_counts)

    p = sub.add_parser("orchards", help="list orchards")
    p.set_defaults(run=_cmd_orchards)

    p = sub.add_parser("export", help="the whole orchard as the API returns it")
    p.add_argument("--orchard", required=True)
    p.set_defaults(run=_cmd_export)

    args = parser.parse_args(argv)
    client = OrchardClient(args.url, resolve_token(args.token), timeout=args.timeout)
    try:
        return args.run(client, args)
    except OrchardError as e:
        sys.stderr.write("orchard_client: error: %s\n" % e)
        return 1
    except OSError as e:
        sys.stderr.write("orchard_client: error: %s\n" % e)
        return 1


if __name__ == "__main__":
    sys.exit(main())

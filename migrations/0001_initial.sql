-- Orchard4D schema v1: orchards, layout, bags/uploads, sessions, jobs, fruits,
-- observations, per-session sizes, fruit identities, API tokens.
-- Times are Unix epoch milliseconds.

CREATE TABLE orchards (
  id          INTEGER PRIMARY KEY,
  name        TEXT NOT NULL UNIQUE,
  create_time INTEGER NOT NULL
);

CREATE TABLE orchard_rows (
  id         INTEGER PRIMARY KEY,
  orchard_id INTEGER NOT NULL REFERENCES orchards(id) ON DELETE CASCADE,
  name       TEXT NOT NULL,
  UNIQUE (orchard_id, name)
);

CREATE TABLE trees (
  id         INTEGER PRIMARY KEY,
  orchard_id INTEGER NOT NULL REFERENCES orchards(id) ON DELETE CASCADE,
  row_id     INTEGER REFERENCES orchard_rows(id) ON DELETE SET NULL,
  name       TEXT NOT NULL,
  x REAL, y REAL, z REAL,
  lat REAL, lon REAL,
  source     TEXT NOT NULL CHECK (source IN ('imported', 'detected')),
  UNIQUE (orchard_id, name)
);

CREATE TABLE bags (
  id          INTEGER PRIMARY KEY,
  sha256      TEXT NOT NULL UNIQUE,
  size_bytes  INTEGER NOT NULL,
  path        TEXT NOT NULL,
  create_time INTEGER NOT NULL
);

CREATE TABLE uploads (
  id             INTEGER PRIMARY KEY,
  orchard_id     INTEGER NOT NULL REFERENCES orchards(id) ON DELETE CASCADE,
  file_name      TEXT NOT NULL,
  size_bytes     INTEGER NOT NULL,
  sha256         TEXT NOT NULL,
  committed_size INTEGER NOT NULL DEFAULT 0,
  state          TEXT NOT NULL CHECK (state IN ('open', 'complete')),
  bag_id         INTEGER REFERENCES bags(id),
  create_time    INTEGER NOT NULL,
  update_time    INTEGER NOT NULL
);
CREATE INDEX uploads_by_content ON uploads (orchard_id, sha256, size_bytes, state);

CREATE TABLE sessions (
  id           INTEGER PRIMARY KEY,
  orchard_id   INTEGER NOT NULL REFERENCES orchards(id) ON DELETE CASCADE,
  date         TEXT NOT NULL,
  row_name     TEXT NOT NULL DEFAULT '',
  state        TEXT NOT NULL CHECK (state IN ('queued', 'processing', 'done', 'failed')),
  summary_json TEXT NOT NULL DEFAULT '{}',
  create_time  INTEGER NOT NULL
);
CREATE INDEX sessions_by_orchard ON sessions (orchard_id, date);

CREATE TABLE session_bags (
  session_id INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  bag_id     INTEGER NOT NULL REFERENCES bags(id),
  file_name  TEXT NOT NULL,
  position   INTEGER NOT NULL,
  PRIMARY KEY (session_id, bag_id)
);

-- What a session's bags hold (the job's inspect stage).
CREATE TABLE bag_topics (
  id          INTEGER PRIMARY KEY,
  session_id  INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  bag_id      INTEGER NOT NULL REFERENCES bags(id),
  topic       TEXT NOT NULL,
  type        TEXT NOT NULL,
  messages    INTEGER NOT NULL,
  first_stamp REAL,
  last_stamp  REAL,
  UNIQUE (session_id, bag_id, topic)
);

CREATE TABLE jobs (
  id               INTEGER PRIMARY KEY,
  kind             TEXT NOT NULL CHECK (kind IN ('localize', 'associate')),
  orchard_id       INTEGER NOT NULL REFERENCES orchards(id) ON DELETE CASCADE,
  session_id       INTEGER REFERENCES sessions(id) ON DELETE SET NULL,
  state            TEXT NOT NULL
                   CHECK (state IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  stage            TEXT NOT NULL DEFAULT '',
  fraction         REAL NOT NULL DEFAULT 0,
  message          TEXT NOT NULL DEFAULT '',
  error_code       INTEGER NOT NULL DEFAULT 0,
  error_message    TEXT NOT NULL DEFAULT '',
  result_json      TEXT NOT NULL DEFAULT '{}',
  params_json      TEXT NOT NULL DEFAULT '{}',
  attempts         INTEGER NOT NULL DEFAULT 0,
  cancel_requested INTEGER NOT NULL DEFAULT 0,
  lease_owner      TEXT NOT NULL DEFAULT '',
  lease_expires    INTEGER NOT NULL DEFAULT 0,
  create_time      INTEGER NOT NULL,
  start_time       INTEGER NOT NULL DEFAULT 0,
  end_time         INTEGER NOT NULL DEFAULT 0
);
CREATE INDEX jobs_by_state ON jobs (state, id);
CREATE INDEX jobs_by_session ON jobs (session_id);

CREATE TABLE job_stage_timings (
  job_id  INTEGER NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  stage   TEXT NOT NULL,
  seconds REAL NOT NULL,
  PRIMARY KEY (job_id, stage)
);

CREATE TABLE fruits (
  id                INTEGER PRIMARY KEY,
  session_id        INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  job_id            INTEGER REFERENCES jobs(id) ON DELETE SET NULL,
  tree_id           INTEGER REFERENCES trees(id) ON DELETE SET NULL,
  x REAL NOT NULL, y REAL NOT NULL, z REAL NOT NULL,
  diameter_m        REAL,
  diameter_sigma_m  REAL,
  observation_count INTEGER NOT NULL DEFAULT 0
);
CREATE INDEX fruits_by_session ON fruits (session_id, tree_id);

CREATE TABLE observations (
  id       INTEGER PRIMARY KEY,
  fruit_id INTEGER NOT NULL REFERENCES fruits(id) ON DELETE CASCADE,
  frame    INTEGER NOT NULL,
  stamp    REAL NOT NULL,
  box_x0 REAL, box_y0 REAL, box_x1 REAL, box_y1 REAL,
  u REAL, v REAL
);
CREATE INDEX observations_by_fruit ON observations (fruit_id);

-- Per-session size estimate of a fruit (sphere fit / mask extent).
CREATE TABLE fruit_sizes (
  fruit_id   INTEGER PRIMARY KEY REFERENCES fruits(id) ON DELETE CASCADE,
  session_id INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  diameter_m REAL,
  sigma_m    REAL,
  method     TEXT NOT NULL,
  points     INTEGER NOT NULL DEFAULT 0
);

CREATE TABLE identities (
  id          INTEGER PRIMARY KEY,
  orchard_id  INTEGER NOT NULL REFERENCES orchards(id) ON DELETE CASCADE,
  job_id      INTEGER REFERENCES jobs(id) ON DELETE SET NULL,
  create_time INTEGER NOT NULL
);

CREATE TABLE identity_members (
  identity_id INTEGER NOT NULL REFERENCES identities(id) ON DELETE CASCADE,
  session_id  INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  fruit_id    INTEGER NOT NULL UNIQUE REFERENCES fruits(id) ON DELETE CASCADE,
  PRIMARY KEY (identity_id, session_id)
);

CREATE TABLE identity_links (
  identity_id INTEGER NOT NULL REFERENCES identities(id) ON DELETE CASCADE,
  from_fruit  INTEGER NOT NULL REFERENCES fruits(id) ON DELETE CASCADE,
  to_fruit    INTEGER NOT NULL REFERENCES fruits(id) ON DELETE CASCADE,
  confidence  REAL NOT NULL,
  PRIMARY KEY (from_fruit, to_fruit)
);

CREATE TABLE tokens (
  id          INTEGER PRIMARY KEY,
  name        TEXT NOT NULL,
  hash        TEXT NOT NULL UNIQUE,
  role        TEXT NOT NULL CHECK (role IN ('viewer', 'uploader', 'admin')),
  orchard     TEXT NOT NULL DEFAULT '',
  create_time INTEGER NOT NULL
);

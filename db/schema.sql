-- affmap store: the schema of one SQLite file (default affmap.db).
--
-- Schema version 1. The program stamps the file with
--   PRAGMA application_id = 1095126352;  -- 0x41464D50, "AFMP"
--   PRAGMA user_version   = 1;           -- this schema's version
-- and refuses a file whose user_version is newer than it knows. Older files
-- are upgraded at open by the forward migrations in db/internal/migrations.cpp
-- (one transaction: all steps or none).
--
-- Conventions, for researchers who query the file with `sqlite3`:
-- - Times are UTC text, ISO 8601 with milliseconds: 2026-12-14T06:03:21.417Z
--   (sorts as text; julianday() and datetime() read it).
-- - Iterations are numbered from 1 within a run (the explorer's interaction
--   number, failed actions included). An iteration is in the file
--   entirely (its iterations row with its sample, metrics, snapshot, scene)
--   or not at all: each is written in one transaction.
-- - Positions are metres in the camera frame of the run's observations;
--   normals are unit vectors.
-- - Labels: 1 = effect, 0 = no effect.
-- - Large JSON (snapshots, iteration states) and point clouds are BLOBs that
--   may be zlib-compressed: a column *_size (or size) holds the uncompressed
--   length, and the blob is compressed exactly when its length differs from
--   it. The sqlite3 shell reads both cases with
--     sqlar_uncompress(blob, size)
--   e.g. SELECT sqlar_uncompress(state, size) FROM snapshots WHERE id = 5;
-- - Deleting a run deletes everything that belongs to it (ON DELETE CASCADE;
--   the program turns PRAGMA foreign_keys on for every connection).

-- One exploration: one affordance explored with one primitive under one config.
CREATE TABLE runs (
  id            INTEGER PRIMARY KEY,
  name          TEXT NOT NULL,
  -- The run's configuration as the run received it (JSON object).
  config        TEXT NOT NULL CHECK (json_valid(config)),
  -- created → running ⇄ paused → finished | stopped | failed; a run that was
  -- running when its process died is marked interrupted at the next open,
  -- and interrupted, stopped and failed runs can be resumed.
  status        TEXT NOT NULL CHECK (status IN ('created', 'running', 'paused', 'finished',
                                                'stopped', 'failed', 'interrupted')),
  -- Why the run is in that status (failure message, who stopped it), or ''.
  status_reason TEXT NOT NULL DEFAULT '',
  created_at    TEXT NOT NULL,
  -- Last change of any column of the row.
  updated_at    TEXT NOT NULL,
  -- First time the run entered running; NULL before.
  started_at    TEXT,
  -- When it reached finished, stopped or failed; NULL otherwise.
  finished_at   TEXT,
  -- Last sign of life of the process running it (each iteration and each
  -- heartbeat); NULL before it first ran.
  heartbeat_at  TEXT,
  -- While running or paused: the process writing it, "host:pid:start-ticks".
  -- Used at open to tell a live writer from a dead one. NULL otherwise.
  owner         TEXT,
  -- JSON array of strings set by operators, and free notes.
  tags          TEXT NOT NULL DEFAULT '[]' CHECK (json_valid(tags) AND json_type(tags) = 'array'),
  notes         TEXT NOT NULL DEFAULT '',
  -- affmap version and commit that created the run.
  code_version  TEXT NOT NULL
);
CREATE INDEX runs_status ON runs (status);

-- One row per completed iteration: the anchor the other tables hang on.
CREATE TABLE iterations (
  id           INTEGER PRIMARY KEY,
  run_id       INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  iteration    INTEGER NOT NULL CHECK (iteration >= 1),
  committed_at TEXT NOT NULL,
  -- The run's own state after the iteration (JSON object: exploration
  -- random generator, counters, robot-side state), what a resume restores
  -- besides the classifier. Possibly compressed (see the conventions).
  state        BLOB NOT NULL,
  state_size   INTEGER NOT NULL CHECK (state_size >= 0),
  UNIQUE (run_id, iteration)
);

-- The labelled interactions the classifier learned, one per iteration at
-- most (an iteration whose action could not be executed has none).
CREATE TABLE samples (
  id              INTEGER PRIMARY KEY,
  run_id          INTEGER NOT NULL,
  iteration       INTEGER NOT NULL,
  -- The supervoxel's feature: `dimension` float32 values, little-endian.
  feature         BLOB NOT NULL,
  dimension       INTEGER NOT NULL CHECK (dimension >= 1 AND length(feature) = 4 * dimension),
  -- Current label (1 effect, 0 no effect); corrections are in `labels`.
  label           INTEGER NOT NULL CHECK (label IN (0, 1)),
  label_source    TEXT NOT NULL CHECK (label_source IN ('detector', 'operator', 'bootstrap')),
  -- The action: primitive, target point and surface normal, arm, supervoxel.
  primitive       TEXT NOT NULL CHECK (primitive IN ('push', 'press', 'lift')),
  target_x        REAL NOT NULL,
  target_y        REAL NOT NULL,
  target_z        REAL NOT NULL,
  normal_x        REAL NOT NULL,
  normal_y        REAL NOT NULL,
  normal_z        REAL NOT NULL,
  arm             TEXT NOT NULL CHECK (arm IN ('automatic', 'left', 'right')),
  segment_id      INTEGER NOT NULL,
  -- The outcome as the robot reported it.
  outcome_status  TEXT NOT NULL CHECK (outcome_status IN ('executed', 'unreachable', 'failed')),
  outcome_reason  TEXT NOT NULL DEFAULT '',
  outcome_arm     TEXT NOT NULL CHECK (outcome_arm IN ('automatic', 'left', 'right')),
  -- Metres after the grasp (lift); NULL when not measured.
  gripper_opening REAL,
  -- Execution time, seconds (robot clock).
  duration        REAL NOT NULL,
  -- Detector-specific evidence (JSON object), e.g. the changed-point count.
  details         TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(details)),
  created_at      TEXT NOT NULL,
  UNIQUE (run_id, iteration),
  FOREIGN KEY (run_id, iteration) REFERENCES iterations (run_id, iteration) ON DELETE CASCADE
);

-- Classifier states: cmm::Model::to_json() (exact: labels, components,
-- random generator, options) WITHOUT its "features" array, which is the
-- features of the run's samples with iteration ≤ this one, in iteration
-- order (samples.feature, exact float32, checked equal when the snapshot is
-- written; affmap puts them back on load, and `affmap runs export` writes
-- the complete model.json). Written at the first iteration, every K
-- iterations (store option snapshot_every) and after each relabel; the state
-- after iteration N is the newest snapshot (largest id) with iteration ≤ N,
-- plus the samples of the iterations after it, learned in order.
CREATE TABLE snapshots (
  id           INTEGER PRIMARY KEY,
  run_id       INTEGER NOT NULL,
  -- The state is the one after this iteration.
  iteration    INTEGER NOT NULL,
  reason       TEXT NOT NULL CHECK (reason IN ('periodic', 'relabel')),
  -- Samples the model had learned (its sample_count()).
  sample_count INTEGER NOT NULL CHECK (sample_count >= 0),
  state        BLOB NOT NULL,
  size         INTEGER NOT NULL CHECK (size >= 0),
  created_at   TEXT NOT NULL,
  FOREIGN KEY (run_id, iteration) REFERENCES iterations (run_id, iteration) ON DELETE CASCADE
);
CREATE INDEX snapshots_run ON snapshots (run_id, id);

-- Quality and diagnostics per iteration (precision, recall, balanced
-- accuracy, timings...). NULL = undefined at that iteration (e.g. no
-- positive in the ground truth yet).
CREATE TABLE metrics (
  id        INTEGER PRIMARY KEY,
  run_id    INTEGER NOT NULL,
  iteration INTEGER NOT NULL,
  name      TEXT NOT NULL CHECK (length(name) > 0),
  value     REAL,
  UNIQUE (run_id, iteration, name),
  FOREIGN KEY (run_id, iteration) REFERENCES iterations (run_id, iteration) ON DELETE CASCADE
);

-- Optional downsampled copies of the observed cloud (every `scene_every`
-- iterations, keeping every `point_stride`-th valid point), for replay and
-- the dashboard's history. Points: point_count × 15 bytes, each x, y, z
-- float32 little-endian then r, g, b uint8; possibly compressed.
CREATE TABLE scenes (
  id           INTEGER PRIMARY KEY,
  run_id       INTEGER NOT NULL,
  iteration    INTEGER NOT NULL,
  frame_id     TEXT NOT NULL,
  point_stride INTEGER NOT NULL CHECK (point_stride >= 1),
  point_count  INTEGER NOT NULL CHECK (point_count >= 0),
  points       BLOB NOT NULL,
  size         INTEGER NOT NULL CHECK (size = 15 * point_count),
  UNIQUE (run_id, iteration),
  FOREIGN KEY (run_id, iteration) REFERENCES iterations (run_id, iteration) ON DELETE CASCADE
);

-- What happened to a run and who did it: operator commands, state changes,
-- resumes, relabels, errors. `origin` says who ("run", "store", "cli",
-- "operator:<name>", ...); `detail` is a JSON object.
CREATE TABLE events (
  id        INTEGER PRIMARY KEY,
  run_id    INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  -- The iteration it belongs to, NULL when none.
  iteration INTEGER,
  at        TEXT NOT NULL,
  origin    TEXT NOT NULL CHECK (length(origin) > 0),
  kind      TEXT NOT NULL CHECK (length(kind) > 0),
  detail    TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(detail))
);
CREATE INDEX events_run ON events (run_id, id);

-- Label corrections: the history of every sample's label. samples.label is
-- the current one; each correction keeps the label and source it replaced.
CREATE TABLE labels (
  id           INTEGER PRIMARY KEY,
  run_id       INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  sample_id    INTEGER NOT NULL REFERENCES samples (id) ON DELETE CASCADE,
  old_label    INTEGER NOT NULL CHECK (old_label IN (0, 1)),
  new_label    INTEGER NOT NULL CHECK (new_label IN (0, 1)),
  old_source   TEXT NOT NULL,
  who          TEXT NOT NULL CHECK (length(who) > 0),
  reason       TEXT NOT NULL DEFAULT '',
  at           TEXT NOT NULL,
  -- The run's last iteration when the correction was made.
  at_iteration INTEGER NOT NULL
);
CREATE INDEX labels_sample ON labels (sample_id);
CREATE INDEX labels_run ON labels (run_id, id);

-- no-transaction
-- Pendulum jobs (issue 36): jobs.kind takes 'pendulum'. A pendulum job is one unit of work,
-- queued and stored as one run (its contact friction angle and seed) whose result is the
-- campaign's JSON. SQLite cannot alter a CHECK constraint, so jobs is rebuilt the documented
-- way (its rows with their rowids, the submission order, and its index kept): foreign keys
-- off around one immediate transaction, which `PRAGMA foreign_keys` cannot be changed inside
-- (hence no sqlx transaction). Rebuilding it again is harmless, so a second process that
-- raced this one to the migration changes nothing.
PRAGMA foreign_keys = OFF;
BEGIN IMMEDIATE;
DROP TABLE IF EXISTS jobs_rebuilt;
CREATE TABLE jobs_rebuilt (
    id               TEXT PRIMARY KEY,
    material_id      TEXT NOT NULL REFERENCES materials (id),
    kind             TEXT NOT NULL CHECK (kind IN ('sweep', 'calibration', 'pendulum')),
    request          TEXT NOT NULL,
    status           TEXT NOT NULL CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
    error            TEXT,
    cancel_requested INTEGER NOT NULL DEFAULT 0,
    runs_total       INTEGER NOT NULL,
    runs_done        INTEGER NOT NULL DEFAULT 0,
    summary          TEXT,
    created_at       TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    started_at       TEXT,
    finished_at      TEXT,
    lease_owner      TEXT,
    step             INTEGER NOT NULL DEFAULT 0,
    design           TEXT,
    engine           TEXT
);
INSERT INTO jobs_rebuilt (rowid, id, material_id, kind, request, status, error,
    cancel_requested, runs_total, runs_done, summary, created_at, started_at, finished_at,
    lease_owner, step, design, engine)
SELECT rowid, id, material_id, kind, request, status, error, cancel_requested, runs_total,
    runs_done, summary, created_at, started_at, finished_at, lease_owner, step, design, engine
FROM jobs;
DROP TABLE jobs;
ALTER TABLE jobs_rebuilt RENAME TO jobs;
CREATE INDEX jobs_status ON jobs (status);
COMMIT;
PRAGMA foreign_keys = ON;

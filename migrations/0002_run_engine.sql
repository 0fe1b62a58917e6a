-- Every run records the engine that computed it: the behaviour fingerprint of the build
-- (a hash of two tiny reference tests, repose::deposit::engine_fingerprint) and the repose
-- version. Runs stored before have neither.
ALTER TABLE runs ADD COLUMN engine TEXT;
ALTER TABLE runs ADD COLUMN repose_version TEXT;

-- Runs of another engine that a resumed job replaced: kept, not mixed into its results.
CREATE TABLE superseded_runs (
    job_id           TEXT NOT NULL REFERENCES jobs (id),
    friction_deg     REAL NOT NULL,
    seed             INTEGER NOT NULL,
    status           TEXT NOT NULL,
    result           TEXT,
    alpha1_mean_deg  REAL,
    alpha2_mean_deg  REAL,
    no_deposit       INTEGER,
    mass_on_plate_kg REAL,
    spilled_mass_kg  REAL,
    error            TEXT,
    wall_s           REAL NOT NULL,
    finished_at      TEXT NOT NULL,
    engine           TEXT,
    repose_version   TEXT,
    superseded_at    TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);

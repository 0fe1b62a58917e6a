-- Pendulum jobs (issue 36): jobs.kind takes 'pendulum'. A pendulum job is one unit of work,
-- queued and stored as one run (its contact friction angle and seed) whose result is the
-- campaign's JSON.
ALTER TABLE jobs DROP CONSTRAINT jobs_kind_check;
ALTER TABLE jobs ADD CONSTRAINT jobs_kind_check
    CHECK (kind IN ('sweep', 'calibration', 'pendulum'));

#!/usr/bin/env python3
"""Runs per hour of one sweep served by one process or by worker processes (BENCHMARKS.md 13.1).

The sweep: bundled M2, friction 25/35/45 deg x 2 seeds at 8% of the fill (six runs, as in
BENCHMARKS 13.3). Each configuration starts its processes on a fresh database, waits until its
workers have registered (their engine fingerprint computed), submits the sweep, and reads the
job's started_at and finished_at (the database's clock) and the runs' own wall times.

  python3 benches/workers_scaling.py target/release/repose postgres://postgres@127.0.0.1:54329/postgres OUT.csv

Configurations, one simulation thread per process unless said:
  single-sqlite-1    repose serve --workers 1 (SQLite)
  single-pg-1        repose serve --workers 1 (PostgreSQL)
  api+1-worker-pg    repose serve --workers 0 + 1 x repose worker --threads 1
  api+2-workers-pg   repose serve --workers 0 + 2 x repose worker --threads 1
  single-sqlite-2    repose serve --workers 2 --run-threads auto (one thread per run, 2 in all)
"""

import csv
import io
import json
import os
import subprocess
import sys
import tempfile
import time
import urllib.request
from datetime import datetime

REPOSE, PG, OUT = sys.argv[1], sys.argv[2], sys.argv[3]
MATERIAL = os.path.join(os.path.dirname(__file__), "..", "examples", "materials", "m2.json")
SWEEP = {"kind": "sweep", "friction_deg": [25, 35, 45], "replicates": 2,
         "fidelity": {"fill_mass_fraction": 0.08}}


def call(addr, method, path, body=None):
    req = urllib.request.Request(f"http://{addr}{path}", data=body, method=method,
                                 headers={"content-type": "application/json"})
    with urllib.request.urlopen(req) as r:
        return r.read().decode()


def fresh_pg(name):
    db = f"scaling_{name.replace('+', '_').replace('-', '_')}_{os.getpid()}"
    subprocess.run(["psql", PG, "-qc", f"DROP DATABASE IF EXISTS {db}"], check=True)
    subprocess.run(["psql", PG, "-qc", f"CREATE DATABASE {db}"], check=True)
    return PG.rsplit("/", 1)[0] + "/" + db


def first_line(p):
    return p.stdout.readline().decode().strip()


def run(name, db, serve_workers, workers, run_threads="shared"):
    procs = []
    try:
        api = subprocess.Popen([REPOSE, "serve", "--bind", "127.0.0.1:0", "--db", db,
                                "--workers", str(serve_workers), "--run-threads", run_threads],
                               stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
        procs.append(api)
        addr = first_line(api).removeprefix("listening on http://")
        for _ in range(workers):
            w = subprocess.Popen([REPOSE, "worker", "--threads", "1", "--db", db],
                                 stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
            procs.append(w)
            first_line(w)
        expected = workers + (1 if serve_workers else 0)
        while len(json.loads(call(addr, "GET", "/v1/workers"))["workers"]) < expected:
            time.sleep(0.2)
        with open(MATERIAL, "rb") as f:
            material = json.loads(call(addr, "POST", "/v1/materials", f.read()))["id"]
        job = json.loads(call(addr, "POST", "/v1/jobs",
                              json.dumps({"material_id": material, **SWEEP}).encode()))["id"]
        while True:
            view = json.loads(call(addr, "GET", f"/v1/jobs/{job}"))
            if view["status"] not in ("queued", "running"):
                break
            time.sleep(0.5)
        assert view["status"] == "succeeded", view
        rows = list(csv.DictReader(io.StringIO(call(addr, "GET", f"/v1/jobs/{job}/runs.csv"))))
        t0 = datetime.fromisoformat(view["started_at"].replace("Z", "+00:00"))
        t1 = datetime.fromisoformat(view["finished_at"].replace("Z", "+00:00"))
        wall = (t1 - t0).total_seconds()
        connections = ""
        if db.startswith("postgres"):
            name_db = db.rsplit("/", 1)[1]
            connections = subprocess.run(
                ["psql", PG, "-Atc",
                 f"SELECT count(*) FROM pg_stat_activity WHERE datname = '{name_db}'"],
                check=True, capture_output=True, text=True).stdout.strip()
            result_bytes = subprocess.run(
                ["psql", db, "-Atc", "SELECT max(length(result)) FROM runs"],
                check=True, capture_output=True, text=True).stdout.strip()
        else:
            result_bytes = ""
        return {"config": name, "runs": len(rows), "wall_s": round(wall, 1),
                "runs_per_hour": round(len(rows) * 3600 / wall, 1),
                "sum_run_wall_s": round(sum(float(r["wall_s"]) for r in rows), 1),
                "workers_used": len({r["worker"] for r in rows}),
                "pg_connections": connections, "max_result_bytes": result_bytes}
    finally:
        for p in procs:
            p.kill()
            p.wait()


def sqlite(name):
    return os.path.join(tempfile.mkdtemp(prefix=f"repose-scaling-{name}-"), "repose.db")


configs = [
    ("single-sqlite-1", lambda n: run(n, sqlite(n), 1, 0)),
    ("single-pg-1", lambda n: run(n, fresh_pg(n), 1, 0)),
    ("api+1-worker-pg", lambda n: run(n, fresh_pg(n), 0, 1)),
    ("api+2-workers-pg", lambda n: run(n, fresh_pg(n), 0, 2)),
    ("single-sqlite-2", lambda n: run(n, sqlite(n), 2, 0, "auto")),
]
with open(OUT, "w", newline="") as out:
    writer = None
    for name, go in configs:
        row = go(name)
        print(row, flush=True)
        if writer is None:
            writer = csv.DictWriter(out, fieldnames=list(row))
            writer.writeheader()
        writer.writerow(row)
        out.flush()

//! Helpers of the service tests: a real server on port 0 with a temporary database (a SQLite
//! file, or a PostgreSQL database when `REPOSE_TEST_POSTGRES` names a server), a small HTTP
//! client, polling, and the small scenes the tests simulate.
#![allow(dead_code)] // each test file uses its own share of the helpers

pub mod meshes;

use std::hash::{Hash, Hasher};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::time::Duration;

use repose::service::client::{Response, request};
use repose::service::{self, Config, DEFAULT_LEASE, Database, Limits, RunThreads, Server};
use serde_json::{Value, json};

/// A fresh folder under the system's temporary directory.
pub fn temp_dir(name: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    let dir = std::env::temp_dir().join(format!("repose-{name}-{}-{nanos}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// The database a service test runs on. Every service test runs on both
/// ([`on_both_backends`]); PostgreSQL's runs need `REPOSE_TEST_POSTGRES`, the URL of a server
/// the tests may create databases on (`.ci/run` starts one with `.ci/postgres`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    Sqlite,
    Postgres,
}

impl Backend {
    /// A fresh database for the test `name`, as a path: a SQLite file, or for PostgreSQL a
    /// `repose.pg` path that [`db_arg`] maps to a database of its own.
    pub fn db(self, name: &str) -> PathBuf {
        let file = match self {
            Self::Sqlite => "repose.db",
            Self::Postgres => "repose.pg",
        };
        temp_dir(name).join(file)
    }
}

/// Each async test function `name(backend: Backend)` listed, as two tests: `sqlite::name` and
/// `postgres::name`. The PostgreSQL variants are ignored (with the reason) by a plain
/// `cargo test`, so that a run without a server reports them as not run, never as passed;
/// `cargo test --test service -- --ignored` with `REPOSE_TEST_POSTGRES` set runs them.
#[allow(unused_macros)]
macro_rules! on_both_backends {
    ($($test:ident),+ $(,)?) => {
        mod sqlite {
            $(
                #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
                async fn $test() {
                    super::$test(crate::common::Backend::Sqlite).await
                }
            )+
        }
        mod postgres {
            $(
                #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
                #[ignore = "PostgreSQL: run with REPOSE_TEST_POSTGRES set and --ignored"]
                async fn $test() {
                    super::$test(crate::common::Backend::Postgres).await
                }
            )+
        }
    };
}
#[allow(unused_imports)]
pub(crate) use on_both_backends;

/// The database at `path` as `--db` spells it: the SQLite file, or for a `.pg` path
/// ([`Backend::db`]) a database of the server `REPOSE_TEST_POSTGRES` names, named after the
/// path and created when missing, so that a test reopening one path reopens one database.
pub async fn db_arg(path: &Path) -> String {
    if path.extension().is_none_or(|e| e != "pg") {
        return path.display().to_string();
    }
    let server = std::env::var("REPOSE_TEST_POSTGRES")
        .expect("REPOSE_TEST_POSTGRES: the URL of a PostgreSQL server for the tests");
    use sqlx::Connection;
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    path.hash(&mut hasher);
    let name = format!("repose_test_{:016x}", hasher.finish());
    let mut admin = sqlx::postgres::PgConnection::connect(&server)
        .await
        .expect("the PostgreSQL server of REPOSE_TEST_POSTGRES answers");
    let exists: Option<i32> = sqlx::query_scalar("SELECT 1 FROM pg_database WHERE datname = $1")
        .bind(&name)
        .fetch_optional(&mut admin)
        .await
        .expect("pg_database");
    if exists.is_none() {
        sqlx::raw_sql(sqlx::AssertSqlSafe(format!("CREATE DATABASE {name}")))
            .execute(&mut admin)
            .await
            .expect("a test database");
    }
    let base = server.rsplit_once('/').map_or(server.as_str(), |(b, _)| b);
    format!("{base}/{name}")
}

/// The database at `path` (see [`db_arg`]).
pub async fn database(path: &Path) -> Database {
    Database::from_arg(&db_arg(path).await).expect("a test database")
}

/// Starts the service on 127.0.0.1:0 with the database `db`.
pub async fn start(db: PathBuf, workers: usize, limits: Limits) -> Server {
    service::start(Config {
        database: database(&db).await,
        bind: "127.0.0.1:0".parse().expect("address"),
        workers,
        run_threads: RunThreads::default(),
        limits,
        api_token: None,
        lease: DEFAULT_LEASE,
        db_connections: repose::service::DEFAULT_DB_CONNECTIONS,
    })
    .await
    .expect("the service starts")
}

/// A server on a fresh database of `backend` (`workers` simulations at once) with bundled M2 registered;
/// returns the server, its address and M2's id.
pub async fn start_with_m2(
    backend: Backend,
    name: &str,
    workers: usize,
    limits: Limits,
) -> (Server, SocketAddr, String) {
    let server = start(backend.db(name), workers, limits).await;
    let addr = server.addr;
    let id = add_material(addr, &m2()).await;
    (server, addr, id)
}

pub async fn call(addr: SocketAddr, method: &str, path: &str, body: Option<&str>) -> Response {
    request(addr, method, path, body.map(str::as_bytes))
        .await
        .expect("the server answers")
}

pub async fn get(addr: SocketAddr, path: &str) -> Response {
    call(addr, "GET", path, None).await
}

pub async fn post(addr: SocketAddr, path: &str, body: &Value) -> Response {
    call(addr, "POST", path, Some(&body.to_string())).await
}

/// Registers a material from its JSON text; returns its id.
pub async fn add_material(addr: SocketAddr, json: &str) -> String {
    let r = call(addr, "POST", "/v1/materials", Some(json)).await;
    assert_eq!(r.status, 201, "{}", r.text());
    r.json()["id"].as_str().expect("id").to_string()
}

/// Submits a job; returns its id.
pub async fn submit(addr: SocketAddr, body: &Value) -> String {
    let r = post(addr, "/v1/jobs", body).await;
    assert_eq!(r.status, 202, "{}", r.text());
    r.json()["id"].as_str().expect("id").to_string()
}

/// Polls the job every 100 ms until `done` holds for its view (a hang guard of 30,000 polls
/// stops a broken test; no timing is asserted).
pub async fn wait_for(addr: SocketAddr, id: &str, done: impl Fn(&Value) -> bool) -> Value {
    for _ in 0..30_000 {
        let r = get(addr, &format!("/v1/jobs/{id}")).await;
        assert_eq!(r.status, 200, "{}", r.text());
        let job = r.json();
        if done(&job) {
            return job;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    panic!("job {id} never reached the awaited state");
}

pub fn is_final(job: &Value) -> bool {
    matches!(
        job["status"].as_str(),
        Some("succeeded" | "failed" | "cancelled")
    )
}

/// About 1-2 s per run: 33 M2 grains, which leave no deposit (means None).
pub fn tiny_fidelity() -> Value {
    json!({ "fill_mass_fraction": 0.01, "rest_speed_m_s": 0.05 })
}

/// About 5-8 s per run: 250 soft M2 grains that heap (measured angles). At 6% of the fill (190
/// grains) some seeds leave no deposit (BENCHMARKS.md A.2), which starves the twin's
/// calibration of data.
pub fn heap_fidelity() -> Value {
    json!({
        "fill_mass_fraction": 0.08,
        "stiffness_scale": 3e-4,
        "lift_speed_m_s": 0.2,
        "rest_speed_m_s": 0.1,
    })
}

pub fn m2() -> String {
    repose::material::bundled_json(repose::material::BundledMaterial::M2)
}

/// The rows of a CSV text as maps from header to cell.
pub fn csv_rows(text: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let headers = reader.headers().expect("header").clone();
    reader
        .records()
        .map(|r| {
            let r = r.expect("record");
            headers
                .iter()
                .zip(r.iter())
                .map(|(h, v)| (h.to_string(), v.to_string()))
                .collect()
        })
        .collect()
}

// Scenes and measures of the engine stability tests (tests/stability_*.rs).

use nalgebra::{UnitQuaternion, Vector3};
use repose::dem::{ClumpTemplate, Material, TimeStepEstimate, Wall, WallShape, World, WorldConfig};
use repose::verify::{ImpactReport, ImpactSetup, ImpactTarget, normal_impact};

/// Natural gravel at its real stiffness: quartz-like density, E = 50 GPa.
pub const GRAVEL: Material = Material {
    density: 2650.0,
    youngs_pa: 5e10,
    poisson: 0.25,
};

/// The default world settings without gravity.
pub fn weightless() -> WorldConfig {
    WorldConfig {
        gravity: Vector3::zeros(),
        ..WorldConfig::default()
    }
}

/// A `normal_impact` of a `radius` [m] gravel sphere at `speed` [m/s] with restitution `e`.
pub fn gravel_impact(target: ImpactTarget, radius: f64, speed: f64, e: f64) -> ImpactSetup {
    ImpactSetup {
        radius_m: radius,
        density: GRAVEL.density,
        youngs_pa: GRAVEL.youngs_pa,
        poisson: GRAVEL.poisson,
        restitution: e,
        speed_m_s: speed,
        ..ImpactSetup::elastic(target)
    }
}

/// `normal_impact(setup)` at the time step `World::auto_time_step(speed, fraction)` chooses
/// for its scene (the sphere, and the wall when it hits one), instead of a set number of
/// steps per Hertz time. Returns the report and the estimate.
pub fn impact_at_auto_step(setup: &ImpactSetup, fraction: f64) -> (ImpactReport, TimeStepEstimate) {
    let material = Material {
        density: setup.density,
        youngs_pa: setup.youngs_pa,
        poisson: setup.poisson,
    };
    let mut w = World::new(material, 0.0, setup.restitution, weightless()).unwrap();
    if setup.target == ImpactTarget::Wall {
        let plane = WallShape::Plane {
            point: Vector3::zeros(),
            normal: -Vector3::x(),
        };
        w.add_wall(Wall::fixed(plane, material, 0.0)).unwrap();
    }
    let (r, v) = (setup.radius_m, setup.speed_m_s);
    add_sphere(&mut w, r, Vector3::zeros(), Vector3::zeros());
    let est = w.auto_time_step(v, fraction).unwrap();
    let m = w.bodies().mass[0];
    let hertz = match setup.target {
        ImpactTarget::Sphere => w.particle_pair().hertz_contact_time(r / 2.0, m / 2.0, v),
        ImpactTarget::Wall => w.wall_pair(0).hertz_contact_time(r, m, v),
    };
    let report = normal_impact(&ImpactSetup {
        steps_per_contact: hertz / est.dt_s,
        ..*setup
    })
    .unwrap();
    (report, est)
}

/// An elastic impact's rebound speed within 1e-3 of the impact speed, and its peak overlap and
/// contact duration within 1% of Hertz.
pub fn assert_elastic_hertz(report: &ImpactReport) {
    let what = (report.setup.target, report.setup.speed_m_s);
    let e = report.realised_restitution;
    assert!((e - 1.0).abs() < 1e-3, "{what:?}: e = {e}");
    let peak = report.peak_overlap_m / report.hertz_peak_overlap_m;
    assert!((peak - 1.0).abs() < 0.01, "{what:?}: peak / Hertz = {peak}");
    let duration = report.contact_duration_s / report.hertz_contact_duration_s;
    assert!(
        (duration - 1.0).abs() < 0.01,
        "{what:?}: t_c / Hertz = {duration}"
    );
}

/// A world of `material` under gravity with a floor plane z = 0 of the same material.
pub fn on_floor(material: Material, friction: f64, restitution: f64) -> World {
    let mut w = World::new(material, friction, restitution, WorldConfig::default()).unwrap();
    let floor = WallShape::Plane {
        point: Vector3::zeros(),
        normal: Vector3::z(),
    };
    w.add_wall(Wall::fixed(floor, material, friction)).unwrap();
    w
}

/// Adds a sphere of radius `r` [m] at `at` moving at `v`; returns its body index.
pub fn add_sphere(w: &mut World, r: f64, at: Vector3<f64>, v: Vector3<f64>) -> usize {
    let t = ClumpTemplate::sphere(r).unwrap();
    w.add_body(
        &t,
        0,
        1.0,
        at,
        UnitQuaternion::identity(),
        v,
        Vector3::zeros(),
    )
}

/// True when every body's position, velocity and angular velocity is finite.
pub fn all_finite(w: &World) -> bool {
    let b = w.bodies();
    b.position
        .iter()
        .chain(&b.velocity)
        .chain(&b.angular_velocity)
        .all(|v| v.iter().all(|c| c.is_finite()))
}

/// Touching sphere-sphere pairs (of different bodies) and sphere-wall pairs, by testing every
/// pair: the reference for the broad phase's `World::contact_count`.
pub fn brute_force_contacts(w: &World) -> (usize, usize) {
    let s = w.spheres();
    let mut spheres = 0;
    for a in 0..s.len() {
        for b in a + 1..s.len() {
            let reach = s.radius[a] + s.radius[b];
            if s.body[a] != s.body[b] && (s.position[b] - s.position[a]).norm() < reach {
                spheres += 1;
            }
        }
    }
    let walls = (0..s.len())
        .map(|a| {
            w.walls()
                .iter()
                .filter(|wall| wall.probe(&s.position[a]).distance < s.radius[a])
                .count()
        })
        .sum();
    (spheres, walls)
}

// Synthetic deposits of the measurement tests (tests/deposit_*.rs).

/// A shell of spheres of radius r whose centres lie on the cone (base radius `base`, slope
/// angle `beta_deg`) offset inwards by r along its normal, spaced by r: their envelope is the
/// cone surface. The lowest ones rest on the floor (z = r).
pub fn cone(beta_deg: f64, base: f64, r: f64) -> Vec<(Vector3<f64>, f64)> {
    let beta = beta_deg.to_radians();
    let t = beta.tan();
    let offset = r / beta.cos();
    let mut out = Vec::new();
    let mut rho = 0.0;
    while (base - rho) * t - offset >= r {
        let z = (base - rho) * t - offset;
        let count = ((std::f64::consts::TAU * rho / r).ceil() as usize).max(1);
        for k in 0..count {
            let phi = std::f64::consts::TAU * k as f64 / count as f64;
            out.push((Vector3::new(rho * phi.cos(), rho * phi.sin(), z), r));
        }
        rho += r * beta.cos();
    }
    out
}

/// Writes `spheres` (centre, radius) [m] as a `spheres.csv` (header `x,y,z,r`) into a fresh
/// temporary folder named after `name`; returns the file's path.
pub fn spheres_csv(name: &str, spheres: &[(Vector3<f64>, f64)]) -> PathBuf {
    let path = temp_dir(name).join("spheres.csv");
    let mut text = String::from("x,y,z,r\n");
    for (c, r) in spheres {
        text += &format!("{},{},{},{}\n", c.x, c.y, c.z, r);
    }
    std::fs::write(&path, text).expect("spheres.csv");
    path
}

/// Starts the `repose` binary with `args` (standard error discarded); returns it and the
/// first line it printed.
pub fn spawn_repose(args: &[&str]) -> (Process, String) {
    use std::io::BufRead;
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_repose"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("repose starts");
    let mut line = String::new();
    std::io::BufReader::new(child.stdout.take().expect("stdout"))
        .read_line(&mut line)
        .expect("the first line");
    (Process(child), line.trim().to_string())
}

/// Starts `repose serve` on port 0 with the database `db` and `flags`; returns it and the
/// address it printed.
pub fn spawn_serve(db: &str, flags: &[&str]) -> (Process, SocketAddr) {
    let mut args = vec!["serve", "--bind", "127.0.0.1:0", "--db", db];
    args.extend_from_slice(flags);
    let (process, line) = spawn_repose(&args);
    let addr = line
        .strip_prefix("listening on http://")
        .unwrap_or_else(|| panic!("unexpected first line {line:?}"))
        .parse()
        .expect("an address");
    (process, addr)
}

/// A child process killed (SIGKILL) and reaped when dropped, so that a failed assertion
/// leaves no server or worker running.
pub struct Process(pub std::process::Child);

impl Process {
    /// Kills it now (SIGKILL), as a crash would.
    pub fn kill(self) {
        drop(self);
    }

    pub fn id(&self) -> u32 {
        self.0.id()
    }
}

impl Drop for Process {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

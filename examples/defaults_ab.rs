//! The defaults of one engine version on many seeds, for an A/B equivalence check between two
//! builds (BENCHMARKS.md 4.1, 5.3).
//!
//! `cargo run --release --example defaults_ab -- run MATERIAL FILL FIRST LAST OUT.csv`
//! runs seeds FIRST..=LAST of the cylinder-lift test at the defaults and `FILL` of the fill
//! mass, `RAYON_NUM_THREADS` (default 2) at once, each on one thread, and writes one row per
//! test. `... compare A.csv B.csv` prints B's change against A per angle, on 8 and 32
//! directions, with the equivalence bound |d| + 1.645 SE (BENCHMARKS.md 5.2).

use std::io::Write;
use std::time::Instant;

use repose::deposit::{Fidelity, TestInputs, dense_mean_angles, run_test};

const SETS: usize = 4;

fn run(args: &[String]) {
    let text = std::fs::read_to_string(&args[0]).expect("material file");
    let material = repose::material::check(&text).1.expect("a valid material");
    let fill: f64 = args[1].parse().expect("fill");
    let first: u64 = args[2].parse().expect("first seed");
    let last: u64 = args[3].parse().expect("last seed");
    let out = std::sync::Mutex::new(std::fs::File::create(&args[4]).expect("output"));
    writeln!(
        out.lock().unwrap(),
        "seed,status,alpha1,alpha2,alpha1_dense,alpha2_dense,steps,fill_steps,lift_steps,rest_steps,wall_s,fill_wall_s,lift_wall_s,rest_wall_s,fill_s,lift_s,rest_s,placed_height,placed_packing,settled_height,settled_packing,fill_rebuilds_per_1000,lift_rebuilds_per_1000,rest_rebuilds_per_1000,spheres"
    )
    .unwrap();
    let next = std::sync::atomic::AtomicU64::new(first);
    let workers: usize = std::env::var("RAYON_NUM_THREADS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2);
    let one_test = |seed: u64| {
        let fidelity = Fidelity {
            fill_mass_fraction: fill,
            ..Fidelity::default()
        };
        let inputs = TestInputs::for_material(&material, 30.0, seed, fidelity);
        let start = Instant::now();
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let result = one.install(|| run_test(&material, &inputs, &mut |_| {}, None));
        let wall = start.elapsed().as_secs_f64();
        let line = match result {
            Ok(r) => {
                let (d1, d2) =
                    dense_mean_angles(&r.state.spheres, (0.0, 0.0), 0.0, &r.inputs.measure, SETS);
                let f = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
                format!(
                    "{seed},ok,{},{},{},{},{},{},{},{},{wall},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                    f(r.alpha1_mean_deg),
                    f(r.alpha2_mean_deg),
                    f(d1.filter(|_| !r.no_deposit)),
                    f(d2.filter(|_| !r.no_deposit)),
                    r.fill.steps + r.lift.steps + r.rest.steps,
                    r.fill.steps,
                    r.lift.steps,
                    r.rest.steps,
                    r.fill.wall_s,
                    r.lift.wall_s,
                    r.rest.wall_s,
                    r.fill.simulated_s,
                    r.lift.simulated_s,
                    r.rest.simulated_s,
                    r.column_placed.height_m,
                    r.column_placed.packing_fraction,
                    r.column_settled.height_m,
                    r.column_settled.packing_fraction,
                    r.fill.rebuilds_per_1000_steps,
                    r.lift.rebuilds_per_1000_steps,
                    r.rest.rebuilds_per_1000_steps,
                    r.spheres
                )
            }
            Err(e) => format!("{seed},failed: {e},,,,,,,,,{wall},,,,,,,,,,,,,,"),
        };
        eprintln!("{line}");
        writeln!(out.lock().unwrap(), "{line}").unwrap();
    };
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                loop {
                    let seed = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    if seed > last {
                        break;
                    }
                    one_test(seed);
                }
            });
        }
    });
}

/// Column `name` of the ok rows of `file`, parsed (empty when the file has no such column).
fn column(file: &str, name: &str) -> Vec<f64> {
    let mut reader = csv::Reader::from_path(file).expect("csv");
    let headers = reader.headers().unwrap().clone();
    let Some(k) = headers.iter().position(|h| h == name) else {
        return Vec::new();
    };
    reader
        .records()
        .map(|r| r.unwrap())
        .filter(|r| &r[1] == "ok")
        .filter_map(|r| r[k].parse().ok())
        .collect()
}

fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, var.sqrt())
}

fn compare(a: &str, b: &str) {
    println!("| angle | tests A / B | A mean (sd) | B mean (sd) | d | SE | abs(d) + 1.645 SE |");
    println!("|---|---|---|---|---|---|---|");
    for name in [
        "alpha1",
        "alpha2",
        "alpha1_dense",
        "alpha2_dense",
        "steps",
        "fill_steps",
        "lift_steps",
        "rest_steps",
        "wall_s",
    ] {
        let (x, y) = (column(a, name), column(b, name));
        if x.len() < 2 || y.len() < 2 {
            continue;
        }
        let ((ma, sa), (mb, sb)) = (mean_sd(&x), mean_sd(&y));
        let d = mb - ma;
        let se = (sa * sa / x.len() as f64 + sb * sb / y.len() as f64).sqrt();
        println!(
            "| {name} | {} / {} | {ma:.3} ({sa:.3}) | {mb:.3} ({sb:.3}) | {d:+.3} | {se:.3} | {:.3} |",
            x.len(),
            y.len(),
            d.abs() + 1.645 * se
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("run") => run(&args[1..]),
        Some("compare") => compare(&args[1], &args[2]),
        _ => eprintln!(
            "usage: defaults_ab run MATERIAL FILL FIRST LAST OUT.csv | compare A.csv B.csv"
        ),
    }
}

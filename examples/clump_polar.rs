//! The grid's maximal balls against the power crust's inner polar balls (Amenta, Choi and
//! Kolluri 2001) as the candidates of the same most-volume greedy, on the shapes of
//! examples/clump_accuracy.rs, with the same accuracy measures (issue 21; BENCHMARKS.md 7.5):
//!
//!     cargo run --release --example clump_polar -- [MAX_SPHERES] [EXTRA] > FILE.csv
//!
//! prints one CSV row per shape, arm and count 1..=MAX_SPHERES (default 40); EXTRA (default
//! `DEFAULT_SAMPLES`, 4000) is the points drawn on the triangles besides the vertices. Arms:
//! - `maximal`: `generate_clump` with `--selection most-volume`.
//! - `power-crust`: the inner polar balls poking out by at most one grid cube h, whole
//!   (`polar_balls`), under `clump_from_candidates`: with the default EXTRA, the clump
//!   `generate_clump` makes with `--selection power-crust` (the default; checked).
//! - `polar-inscribed`: a control: every pole's ball shrunk to its centre's distance to the
//!   surface (never pokes out).
//!
//! Seconds: to the largest clump from the mesh (polar arms: sampling, Voronoi cells, poles and greedy).
//! Per shape, stderr gets the poles' count, the discarded ones and how far the chosen balls
//! poke out.

#[path = "../tests/common/meshes.rs"]
mod meshes;

use std::time::Instant;

use repose::dem::Sphere;
use repose::mesh::{
    ClumpTarget, DEFAULT_RESOLUTION, DEFAULT_SAMPLES, Selection, check_solid, clump_accuracy,
    clump_from_candidates, generate_clump, inner_poles, mesh_properties,
};

fn main() {
    let number = |k: usize, default: usize| {
        std::env::args()
            .nth(k)
            .map_or(default, |a| a.parse().expect("a whole number"))
    };
    let (max, extra) = (number(1, 40), number(2, DEFAULT_SAMPLES));
    println!(
        "shape,n,arm,volume_error,moment_error_1,moment_error_2,moment_error_3,\
         surface_mean,surface_max,dice,seconds"
    );
    for (name, mut mesh) in meshes::clump_bench_shapes() {
        check_solid(&mut mesh).expect("a solid");
        let exact = mesh_properties(&mesh);
        let target = ClumpTarget::Spheres(max);
        let (lo, hi) = mesh.bounds();
        let h = (hi - lo).max() / DEFAULT_RESOLUTION as f64;

        let start = Instant::now();
        let maximal = generate_clump(&mesh, target, Selection::MostVolume, DEFAULT_RESOLUTION);
        let maximal_s = start.elapsed().as_secs_f64();

        let start = Instant::now();
        let poles = inner_poles(&mesh, extra);
        let poles_s = start.elapsed().as_secs_f64();
        let kept: Vec<Sphere> = poles
            .iter()
            .filter(|p| p.ball.radius - p.inscribed <= h)
            .map(|p| p.ball)
            .collect();
        let start = Instant::now();
        let polar = clump_from_candidates(&mesh, &kept, target, DEFAULT_RESOLUTION);
        let polar_s = poles_s + start.elapsed().as_secs_f64();
        if extra == DEFAULT_SAMPLES {
            let product = generate_clump(&mesh, target, Selection::PowerCrust, DEFAULT_RESOLUTION);
            assert_eq!(product, polar, "{name}: the product's power crust");
        }
        let inscribed: Vec<Sphere> = poles
            .iter()
            .map(|p| Sphere {
                centre: p.ball.centre,
                radius: p.inscribed,
            })
            .collect();
        let start = Instant::now();
        let inscribed = clump_from_candidates(&mesh, &inscribed, target, DEFAULT_RESOLUTION);
        let inscribed_s = poles_s + start.elapsed().as_secs_f64();

        let poke = |s: &Sphere| {
            let p = poles.iter().find(|p| p.ball == *s).expect("a pole");
            (p.ball.radius - p.inscribed) / h
        };
        let (sum, most) = polar
            .iter()
            .map(poke)
            .fold((0.0, 0.0f64), |(a, m), o| (a + o, m.max(o)));
        eprintln!(
            "{name}: {} distinct inner poles, {} discarded (poking out by more than h = \
             {h:.3e} m); the {} chosen poke out by {:.2} h on average, {most:.2} h at most",
            poles.len(),
            poles.len() - kept.len(),
            polar.len(),
            sum / polar.len().max(1) as f64
        );
        for (arm, clump, seconds) in [
            ("maximal", &maximal, maximal_s),
            ("power-crust", &polar, polar_s),
            ("polar-inscribed", &inscribed, inscribed_s),
        ] {
            for n in 1..=clump.len() {
                let a = clump_accuracy(&mesh, &exact, &clump[..n], DEFAULT_RESOLUTION);
                let [m1, m2, m3] = a.principal_moment_errors;
                println!(
                    "{name},{n},{arm},{},{m1},{m2},{m3},{},{},{},{seconds}",
                    a.volume_error, a.surface_deviation_mean, a.surface_deviation_max, a.dice
                );
            }
        }
    }
}

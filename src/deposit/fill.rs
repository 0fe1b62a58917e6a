//! The fill of the cylinder-lift test: where each grain is placed before the test starts, and
//! what the column looks like (its height and packing fraction).

use nalgebra::{UnitQuaternion, Vector3};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::dem::{ClumpTemplate, EngineError};
use crate::material::Grain;

/// Sphere gaps of the fill are this much larger than contact, so no two grains touch at the
/// start [-].
const FILL_CLEARANCE: f64 = 1.02;

/// Where the fill puts a grain: centre of mass \[m\] and orientation of its principal frame.
pub type Placement = (Vector3<f64>, UnitQuaternion<f64>);

/// A uniformly random orientation (Shoemake's method).
pub(crate) fn random_orientation(rng: &mut ChaCha8Rng) -> UnitQuaternion<f64> {
    let tau = std::f64::consts::TAU;
    let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
    UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        u1.sqrt() * (tau * u3).cos(),
        (1.0 - u1).sqrt() * (tau * u2).sin(),
        (1.0 - u1).sqrt() * (tau * u2).cos(),
        u1.sqrt() * (tau * u3).sin(),
    ))
}

/// Places the grains, in their order, by deposition: each clump, with a uniformly random
/// orientation, drops straight down until one of its spheres rests on the floor or on a sphere
/// placed before it, at the lowest (centre of mass) of `candidates` random points of the
/// cylinder's cross-section. The column is loose but
/// without gaps to fall through, so grains settle by a fraction of their size instead of
/// free-falling from a lattice (a lattice of the largest grain's pitch drops M3's grains
/// ~15 cm, and their small tip spheres then overlap beyond the guard at softened stiffness;
/// depositing bounding spheres instead of the clumps leaves spiky M3 grains a column 9x its
/// settled height). Returns (centre of mass, orientation) per grain.
pub fn fill_column(
    grains: &[Grain],
    templates: &[ClumpTemplate],
    cyl_r: f64,
    rng: &mut ChaCha8Rng,
    candidates: usize,
) -> Result<Vec<Placement>, EngineError> {
    let r_max = grains
        .iter()
        .flat_map(|g| {
            templates[g.template]
                .spheres
                .iter()
                .map(|s| s.radius * g.scale_m)
        })
        .fold(0.0, f64::max);
    // Columns of a 2D grid over the cross-section, each listing the spheres whose centre lies
    // in it (at any height), by height; a cell of 2 r_max makes the 3x3 block around a sphere
    // hold every sphere it can touch.
    let cell = 2.0 * r_max * FILL_CLEARANCE;
    let side = (2.0 * cyl_r / cell).ceil() as usize + 1;
    let index = |v: f64| (((v + cyl_r) / cell).floor().max(0.0) as usize).min(side - 1);
    let mut columns: Vec<Vec<(Vector3<f64>, f64)>> = vec![Vec::new(); side * side];
    let mut out = Vec::with_capacity(grains.len());
    let tau = std::f64::consts::TAU;
    for g in grains {
        let template = &templates[g.template];
        let reach = cyl_r - template.bounding_radius() * g.scale_m;
        if reach <= 0.0 {
            return Err(EngineError::InvalidInput(
                "test.cylinder_diameter_mm: the cylinder is narrower than the largest grain"
                    .to_string(),
            ));
        }
        let q = random_orientation(rng);
        let offsets: Vec<(Vector3<f64>, f64)> = template
            .spheres
            .iter()
            .map(|s| (q * (s.centre * g.scale_m), s.radius * g.scale_m))
            .collect();
        let mut best = Vector3::new(0.0, 0.0, f64::MAX);
        for _ in 0..candidates.max(1) {
            let radial = reach * rng.random::<f64>().sqrt();
            let angle = rng.random_range(0.0..tau);
            let (x, y) = (radial * angle.cos(), radial * angle.sin());
            // Lowest centre-of-mass height at which no sphere reaches below the floor or into
            // a placed sphere.
            let mut z: f64 = 0.0;
            for (o, r) in &offsets {
                let (sx, sy) = (x + o.x, y + o.y);
                z = z.max(r * FILL_CLEARANCE - o.z);
                let (ci, cj) = (index(sx), index(sy));
                for i in ci.saturating_sub(1)..=(ci + 1).min(side - 1) {
                    for j in cj.saturating_sub(1)..=(cj + 1).min(side - 1) {
                        // From the top down, until no lower sphere can lift the grain higher.
                        for (p, rp) in columns[i * side + j].iter().rev() {
                            if p.z + (r + r_max) * FILL_CLEARANCE - o.z <= z {
                                break;
                            }
                            let reach2 = ((r + rp) * FILL_CLEARANCE).powi(2);
                            let d2 = (sx - p.x).powi(2) + (sy - p.y).powi(2);
                            if d2 < reach2 {
                                z = z.max(p.z + (reach2 - d2).sqrt() - o.z);
                            }
                        }
                    }
                }
            }
            if z < best.z {
                best = Vector3::new(x, y, z);
            }
        }
        for &(o, r) in &offsets {
            let centre = best + o;
            let column = &mut columns[index(centre.x) * side + index(centre.y)];
            column.insert(
                column.partition_point(|(p, _)| p.z <= centre.z),
                (centre, r),
            );
        }
        out.push((best, q));
    }
    Ok(out)
}

/// The column's height and density.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ColumnShape {
    /// Mean height of the column's top surface \[m\]: over square cells of one d50 covering the
    /// cross-section, the top of the highest sphere of each cell (a lone grain on top counts
    /// for its cell only).
    pub height_m: f64,
    /// Solid volume over the cylinder's volume up to that height [-].
    pub packing_fraction: f64,
}

/// The shape of the column of `spheres` (centre, radius \[m\]) in a cylinder of radius `cyl_r`
/// \[m\] on a floor at z = 0, holding `solid_volume` [m^3] of grains, with cells of `cell` \[m\].
pub fn column_shape(
    spheres: &[(Vector3<f64>, f64)],
    solid_volume: f64,
    cyl_r: f64,
    cell: f64,
) -> ColumnShape {
    let side = (2.0 * cyl_r / cell).ceil().max(1.0) as usize;
    let index = |v: f64| (((v + cyl_r) / cell).floor().max(0.0) as usize).min(side - 1);
    let mut top = vec![f64::NAN; side * side];
    for (c, r) in spheres {
        let k = index(c.x) * side + index(c.y);
        top[k] = top[k].max(c.z + r);
    }
    let tops: Vec<f64> = top.into_iter().filter(|t| t.is_finite()).collect();
    if tops.is_empty() {
        return ColumnShape::default();
    }
    let height_m = tops.iter().sum::<f64>() / tops.len() as f64;
    ColumnShape {
        height_m,
        packing_fraction: solid_volume / (std::f64::consts::PI * cyl_r * cyl_r * height_m),
    }
}

/// The spheres (centre, radius \[m\]) of `grains` placed at `placed`.
pub fn placed_spheres(
    grains: &[Grain],
    templates: &[ClumpTemplate],
    placed: &[Placement],
) -> Vec<(Vector3<f64>, f64)> {
    grains
        .iter()
        .zip(placed)
        .flat_map(|(g, (p, q))| {
            templates[g.template]
                .spheres
                .iter()
                .map(move |s| (p + q * (s.centre * g.scale_m), s.radius * g.scale_m))
        })
        .collect()
}

//! Mass properties of sphere unions against closed forms: two overlapping spheres (the lens
//! formula and exact axisymmetric integrals) and well-separated spheres (parallel-axis sum).

use nalgebra::Vector3;

use super::Check;
use crate::dem::{DEFAULT_MASS_RESOLUTION, MassProperties, Sphere};

use std::f64::consts::PI;

/// Exact volume, centre (on the axis) and inertia (axial, transverse about the centre of mass)
/// of the union of spheres (r1 at the origin, r2 at z = d), d < r1 + r2, |r1 - r2| < d.
/// The union's cross-section radius^2 is a quadratic in z on each side of the plane where the
/// spheres intersect, so 3-point Gauss-Legendre integrates every moment exactly.
pub fn exact_two_sphere_union(r1: f64, r2: f64, d: f64) -> (f64, f64, f64, f64) {
    let z_star = (d * d + r1 * r1 - r2 * r2) / (2.0 * d);
    let pieces = [(-r1, z_star, 0.0, r1), (z_star, d + r2, d, r2)];
    let nodes = [-(0.6f64).sqrt(), 0.0, (0.6f64).sqrt()];
    let weights = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];
    let (mut v, mut m1, mut m2, mut rho4) = (0.0, 0.0, 0.0, 0.0);
    for (a, b, c, r) in pieces {
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        for (x, w) in nodes.iter().zip(weights) {
            let z = mid + half * x;
            let rho2: f64 = r * r - (z - c) * (z - c);
            let area = PI * rho2;
            v += w * half * area;
            m1 += w * half * area * z;
            m2 += w * half * area * z * z;
            rho4 += w * half * PI * rho2 * rho2;
        }
    }
    let zc = m1 / v;
    let axial = 0.5 * rho4;
    let transverse = 0.25 * rho4 + m2 - v * zc * zc;
    (v, zc, axial, transverse)
}

/// The lens formula for the volume of two overlapping spheres:
/// V = V1 + V2 - pi (r1 + r2 - d)^2 (d^2 + 2 d (r1 + r2) - 3 (r1 - r2)^2) / (12 d).
pub fn lens_union_volume(r1: f64, r2: f64, d: f64) -> f64 {
    let cap = PI * (r1 + r2 - d).powi(2) * (d * d + 2.0 * d * (r1 + r2) - 3.0 * (r1 - r2).powi(2))
        / (12.0 * d);
    4.0 / 3.0 * PI * (r1.powi(3) + r2.powi(3)) - cap
}

/// Two overlapping spheres along a tilted axis at the default resolution: volume within 0.05%,
/// principal moments within 0.2%.
pub fn lens_checks() -> Vec<Check> {
    let (r1, r2, d) = (1.0, 0.7, 1.1);
    let axis = Vector3::new(1.0, 2.0, 2.0).normalize();
    let spheres = [
        Sphere {
            centre: Vector3::new(0.1, -0.2, 0.3),
            radius: r1,
        },
        Sphere {
            centre: Vector3::new(0.1, -0.2, 0.3) + axis * d,
            radius: r2,
        },
    ];
    let name = "mass properties, two overlapping spheres (lens)";
    let Ok(m) = MassProperties::of_union(&spheres, DEFAULT_MASS_RESOLUTION) else {
        return vec![Check::new(name, "integration failed", f64::NAN, 1.0, 0.0)];
    };
    let (_, zc, axial, transverse) = exact_two_sphere_union(r1, r2, d);
    let com = spheres[0].centre + axis * zc;
    // Ascending: the axial moment is the smallest for this elongated body.
    vec![
        Check::new(
            name,
            "volume (lens formula)",
            m.volume,
            lens_union_volume(r1, r2, d),
            5e-4,
        ),
        Check::new(
            name,
            "centre of mass offset along the axis",
            (m.centre_of_mass - spheres[0].centre).dot(&axis),
            (com - spheres[0].centre).dot(&axis),
            2e-3,
        ),
        Check::new(name, "axial moment", m.principal_moments.x, axial, 2e-3),
        Check::new(
            name,
            "transverse moment",
            m.principal_moments.z,
            transverse,
            2e-3,
        ),
    ]
}

/// Four well-separated spheres of different radii: volume is the sum and the inertia tensor
/// the parallel-axis sum, within 0.05% and 0.2%.
pub fn separated_spheres_checks() -> Vec<Check> {
    let spheres = [
        Sphere {
            centre: Vector3::new(0.0, 0.0, 0.0),
            radius: 1.0,
        },
        Sphere {
            centre: Vector3::new(3.0, 0.5, 0.0),
            radius: 0.8,
        },
        Sphere {
            centre: Vector3::new(-0.5, 2.8, 1.0),
            radius: 0.6,
        },
        Sphere {
            centre: Vector3::new(0.7, -0.4, -2.6),
            radius: 0.9,
        },
    ];
    let name = "mass properties, separated spheres (parallel axes)";
    let Ok(m) = MassProperties::of_union(&spheres, DEFAULT_MASS_RESOLUTION) else {
        return vec![Check::new(name, "integration failed", f64::NAN, 1.0, 0.0)];
    };
    let vol = |r: f64| 4.0 / 3.0 * PI * r.powi(3);
    let volume: f64 = spheres.iter().map(|s| vol(s.radius)).sum();
    let com = spheres
        .iter()
        .map(|s| s.centre * vol(s.radius))
        .sum::<Vector3<f64>>()
        / volume;
    let mut inertia = nalgebra::Matrix3::zeros();
    for s in &spheres {
        let v = vol(s.radius);
        let r = s.centre - com;
        inertia += nalgebra::Matrix3::identity()
            * (0.4 * v * s.radius * s.radius + v * r.norm_squared())
            - r * r.transpose() * v;
    }
    let eig = nalgebra::SymmetricEigen::new(inertia);
    let mut exact: Vec<f64> = eig.eigenvalues.iter().copied().collect();
    exact.sort_by(f64::total_cmp);
    let mut checks = vec![Check::new(name, "volume", m.volume, volume, 5e-4)];
    for (k, exact) in exact.iter().enumerate() {
        checks.push(Check::new(
            name,
            format!("principal moment {}", k + 1),
            m.principal_moments[k],
            *exact,
            2e-3,
        ));
    }
    checks
}

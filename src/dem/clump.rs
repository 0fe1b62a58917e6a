//! Clump templates: rigid unions of overlapping spheres, and their mass properties.

use nalgebra::{Matrix3, Rotation3, SymmetricEigen, UnitQuaternion, Vector3};

use super::error::EngineError;

/// One sphere of a clump: centre \[m\] in the clump's frame and radius \[m\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    /// Centre in the clump's frame \[m\].
    pub centre: Vector3<f64>,
    /// Radius \[m\].
    pub radius: f64,
}

/// Mass properties of a union of spheres at unit density, with the integration error estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct MassProperties {
    /// Volume of the union [m^3] (overlaps counted once).
    pub volume: f64,
    /// Centre of mass in the input frame \[m\].
    pub centre_of_mass: Vector3<f64>,
    /// Inertia tensor about the centre of mass at unit density, input axes [m^5].
    pub inertia: Matrix3<f64>,
    /// Principal moments at unit density, ascending [m^5].
    pub principal_moments: Vector3<f64>,
    /// Principal axes as columns (right-handed), input frame.
    pub principal_axes: Matrix3<f64>,
    /// Estimated relative error of the volume: |V(n) - V(n/2)| / V(n) [-] (0 when exact).
    pub volume_error_estimate: f64,
    /// Estimated relative error of the principal moments, same estimator [-].
    pub inertia_error_estimate: f64,
    /// Cells along the longest edge of the bounding box used by the integration.
    pub resolution: usize,
}

/// Default number of integration cells along the longest edge of a clump's bounding box.
pub const DEFAULT_MASS_RESOLUTION: usize = 80;

impl MassProperties {
    /// Mass properties of the union of `spheres`, by a deterministic grid integration: the
    /// bounding box is cut into `resolution` columns along its longest horizontal edge (square
    /// cells) and along each column's centre line the union of the spheres' chords is integrated
    /// exactly in z. A single sphere is computed in closed form.
    pub fn of_union(spheres: &[Sphere], resolution: usize) -> Result<Self, EngineError> {
        validate_spheres(spheres)?;
        if resolution < 4 {
            return Err(EngineError::InvalidInput(format!(
                "mass resolution: needs at least 4 cells, got {resolution}"
            )));
        }
        if spheres.len() == 1 {
            let s = spheres[0];
            let volume = 4.0 / 3.0 * std::f64::consts::PI * s.radius.powi(3);
            let moment = 0.4 * volume * s.radius * s.radius;
            return Ok(Self {
                volume,
                centre_of_mass: s.centre,
                inertia: Matrix3::from_diagonal_element(moment),
                principal_moments: Vector3::repeat(moment),
                principal_axes: Matrix3::identity(),
                volume_error_estimate: 0.0,
                inertia_error_estimate: 0.0,
                resolution,
            });
        }
        let fine = integrate_union(spheres, resolution);
        let coarse = integrate_union(spheres, (resolution / 2).max(2));
        let (volume, centre, inertia) = fine.central();
        let (volume_c, _, inertia_c) = coarse.central();
        let (moments, axes) = principal(&inertia);
        let (moments_c, _) = principal(&inertia_c);
        let inertia_error = (0..3)
            .map(|k| ((moments[k] - moments_c[k]) / moments[k]).abs())
            .fold(0.0, f64::max);
        Ok(Self {
            volume,
            centre_of_mass: centre,
            inertia,
            principal_moments: moments,
            principal_axes: axes,
            volume_error_estimate: ((volume - volume_c) / volume).abs(),
            inertia_error_estimate: inertia_error,
            resolution,
        })
    }
}

fn validate_spheres(spheres: &[Sphere]) -> Result<(), EngineError> {
    if spheres.is_empty() {
        return Err(EngineError::InvalidInput(
            "clump: has no sphere".to_string(),
        ));
    }
    for (i, s) in spheres.iter().enumerate() {
        if !(s.radius.is_finite() && s.radius > 0.0) {
            return Err(EngineError::InvalidInput(format!(
                "clump.spheres[{i}].r: radius must be a positive number, got {}",
                s.radius
            )));
        }
        if !s.centre.iter().all(|c| c.is_finite()) {
            return Err(EngineError::InvalidInput(format!(
                "clump.spheres[{i}]: centre must be finite"
            )));
        }
    }
    Ok(())
}

/// Raw moments of the union: integral of 1, x, xx^T over the body.
struct RawMoments {
    volume: f64,
    first: Vector3<f64>,
    second: Matrix3<f64>,
}

impl RawMoments {
    /// Volume, centre of mass and inertia tensor about the centre of mass.
    fn central(&self) -> (f64, Vector3<f64>, Matrix3<f64>) {
        let c = self.first / self.volume;
        let second_c = self.second - self.volume * c * c.transpose();
        let inertia = Matrix3::identity() * second_c.trace() - second_c;
        (self.volume, c, inertia)
    }
}

fn integrate_union(spheres: &[Sphere], resolution: usize) -> RawMoments {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for s in spheres {
        lo = lo.inf(&(s.centre - Vector3::repeat(s.radius)));
        hi = hi.sup(&(s.centre + Vector3::repeat(s.radius)));
    }
    let h = (hi.x - lo.x).max(hi.y - lo.y) / resolution as f64;
    let nx = ((hi.x - lo.x) / h).ceil() as usize;
    let ny = ((hi.y - lo.y) / h).ceil() as usize;
    // The columns overhang the box along the shorter edge; centred on the box, they sample a
    // symmetric union symmetrically (no spurious offset of the centre of mass).
    let x0 = 0.5 * (lo.x + hi.x - nx as f64 * h);
    let y0 = 0.5 * (lo.y + hi.y - ny as f64 * h);
    let area = h * h;
    let mut m = RawMoments {
        volume: 0.0,
        first: Vector3::zeros(),
        second: Matrix3::zeros(),
    };
    let mut chords: Vec<(f64, f64)> = Vec::with_capacity(spheres.len());
    for ix in 0..nx {
        let x = x0 + (ix as f64 + 0.5) * h;
        for iy in 0..ny {
            let y = y0 + (iy as f64 + 0.5) * h;
            chords.clear();
            for s in spheres {
                let d2 = (x - s.centre.x).powi(2) + (y - s.centre.y).powi(2);
                let r2 = s.radius * s.radius;
                if d2 < r2 {
                    let half = (r2 - d2).sqrt();
                    chords.push((s.centre.z - half, s.centre.z + half));
                }
            }
            if chords.is_empty() {
                continue;
            }
            chords.sort_by(|a, b| a.0.total_cmp(&b.0));
            // Integrals over the union of the chords of 1, z and z^2.
            let (mut l, mut z1, mut z2) = (0.0, 0.0, 0.0);
            let mut add = |a: f64, b: f64| {
                l += b - a;
                z1 += 0.5 * (b * b - a * a);
                z2 += (b * b * b - a * a * a) / 3.0;
            };
            let (mut a, mut b) = chords[0];
            for &(c, d) in &chords[1..] {
                if c > b {
                    add(a, b);
                    a = c;
                    b = d;
                } else {
                    b = b.max(d);
                }
            }
            add(a, b);
            // Within a cell, x^2 averages to x_c^2 + h^2/12 (likewise y^2).
            let xx = x * x + h * h / 12.0;
            let yy = y * y + h * h / 12.0;
            m.volume += area * l;
            m.first += area * Vector3::new(x * l, y * l, z1);
            m.second += area
                * Matrix3::new(
                    xx * l,
                    x * y * l,
                    x * z1,
                    x * y * l,
                    yy * l,
                    y * z1,
                    x * z1,
                    y * z1,
                    z2,
                );
        }
    }
    m
}

/// Principal moments (ascending) and right-handed principal axes of a symmetric tensor.
fn principal(inertia: &Matrix3<f64>) -> (Vector3<f64>, Matrix3<f64>) {
    let eig = SymmetricEigen::new(*inertia);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let moments = Vector3::new(
        eig.eigenvalues[order[0]],
        eig.eigenvalues[order[1]],
        eig.eigenvalues[order[2]],
    );
    let mut axes = Matrix3::from_columns(&[
        eig.eigenvectors.column(order[0]).into_owned(),
        eig.eigenvectors.column(order[1]).into_owned(),
        eig.eigenvectors.column(order[2]).into_owned(),
    ]);
    if axes.determinant() < 0.0 {
        axes.set_column(2, &(-axes.column(2)));
    }
    (moments, axes)
}

/// A clump shape: its spheres expressed in the principal frame (origin at the centre of mass,
/// axes along the principal axes), with its unit-density mass properties.
#[derive(Debug, Clone, PartialEq)]
pub struct ClumpTemplate {
    /// Spheres in the principal body frame \[m\].
    pub spheres: Vec<Sphere>,
    /// Mass properties of the union, computed in the input frame.
    pub mass: MassProperties,
    /// Rotation from the body (principal) frame to the input frame.
    pub body_to_input: UnitQuaternion<f64>,
}

impl ClumpTemplate {
    /// Template from spheres in any frame, integrated at [`DEFAULT_MASS_RESOLUTION`].
    pub fn new(spheres: &[Sphere]) -> Result<Self, EngineError> {
        Self::with_resolution(spheres, DEFAULT_MASS_RESOLUTION)
    }

    /// Template from spheres in any frame, integrated with `resolution` cells along the longest
    /// edge.
    pub fn with_resolution(spheres: &[Sphere], resolution: usize) -> Result<Self, EngineError> {
        let mass = MassProperties::of_union(spheres, resolution)?;
        let rot = Rotation3::from_matrix_unchecked(mass.principal_axes);
        let to_body = rot.inverse();
        let body_spheres = spheres
            .iter()
            .map(|s| Sphere {
                centre: to_body * (s.centre - mass.centre_of_mass),
                radius: s.radius,
            })
            .collect();
        Ok(Self {
            spheres: body_spheres,
            body_to_input: UnitQuaternion::from_rotation_matrix(&rot),
            mass,
        })
    }

    /// A single sphere of radius `radius` \[m\].
    pub fn sphere(radius: f64) -> Result<Self, EngineError> {
        Self::new(&[Sphere {
            centre: Vector3::zeros(),
            radius,
        }])
    }

    /// True for a one-sphere clump (the engine's fast path).
    pub fn is_sphere(&self) -> bool {
        self.spheres.len() == 1
    }

    /// Radius of the volume-equivalent sphere \[m\].
    pub fn equivalent_radius(&self) -> f64 {
        (3.0 * self.mass.volume / (4.0 * std::f64::consts::PI)).cbrt()
    }

    /// Radius of the smallest sphere enclosing the clump about its centre of mass \[m\].
    pub fn bounding_radius(&self) -> f64 {
        self.spheres
            .iter()
            .map(|s| s.centre.norm() + s.radius)
            .fold(0.0, f64::max)
    }
}

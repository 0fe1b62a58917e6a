//! Wall primitives: the few rigid surfaces the cylinder-lift test needs.
//!
//! Every primitive answers one question: the point of its surface closest to a sphere centre.
//! A sphere touches a wall when that distance is below its radius; the contact normal runs from
//! the closest point to the centre. Disc and shell are zero-thickness surfaces, so their edges
//! (the disc's rim, the shell's bottom and top rims) are contacted as circles.

use nalgebra::Vector3;

use super::material::Material;

/// Geometry of a wall. Axes of disc and shell are vertical (z) in the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WallShape {
    /// Infinite plane through `point` with unit `normal`; spheres are kept on the normal side.
    Plane {
        /// A point of the plane \[m\].
        point: Vector3<f64>,
        /// Unit normal, towards the side the spheres are kept on.
        normal: Vector3<f64>,
    },
    /// Horizontal disc (flat face plus rim edge), centre `centre`, radius `radius` \[m\].
    Disc {
        /// Centre of the disc \[m\].
        centre: Vector3<f64>,
        /// Radius \[m\].
        radius: f64,
    },
    /// Vertical cylindrical shell of inner radius `radius` \[m\] spanning z in
    /// [base.z, base.z + height], axis through `base`; contacted from inside and at its rims.
    CylinderShell {
        /// Centre of the bottom rim \[m\].
        base: Vector3<f64>,
        /// Inner radius \[m\].
        radius: f64,
        /// Height \[m\].
        height: f64,
    },
}

/// A wall: shape, material, Coulomb friction of particle-wall contacts, and a prescribed
/// constant velocity [m/s] (the shape translates; `offset` is the displacement so far \[m\]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    /// Its geometry, at the start (before `offset`).
    pub shape: WallShape,
    /// The solid it is made of (Hertz-Mindlin stiffness).
    pub material: Material,
    /// Friction coefficient mu of particle-wall contacts [-].
    pub friction: f64,
    /// Translation velocity [m/s].
    pub velocity: Vector3<f64>,
    /// Displacement since the start \[m\].
    pub offset: Vector3<f64>,
}

impl Wall {
    /// A fixed wall.
    pub fn fixed(shape: WallShape, material: Material, friction: f64) -> Self {
        Self {
            shape,
            material,
            friction,
            velocity: Vector3::zeros(),
            offset: Vector3::zeros(),
        }
    }

    /// Closest point of the wall surface to `p` and the normal to use when `p` lies on the
    /// surface itself (or, for a plane, always).
    pub fn closest_point(&self, p: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        match self.shape {
            WallShape::Plane { point, normal } => {
                let q = point + self.offset;
                (p - normal * (p - q).dot(&normal), normal)
            }
            WallShape::Disc { centre, radius } => {
                let c = centre + self.offset;
                let d = p - c;
                let rho = (d.x * d.x + d.y * d.y).sqrt();
                let up = Vector3::z();
                let face_normal = if d.z >= 0.0 { up } else { -up };
                if rho <= radius {
                    (Vector3::new(p.x, p.y, c.z), face_normal)
                } else {
                    let s = radius / rho;
                    (Vector3::new(c.x + d.x * s, c.y + d.y * s, c.z), face_normal)
                }
            }
            WallShape::CylinderShell {
                base,
                radius,
                height,
            } => {
                let b = base + self.offset;
                let d = p - b;
                let rho = (d.x * d.x + d.y * d.y).sqrt();
                let z = d.z.clamp(0.0, height);
                if rho > 0.0 {
                    let s = radius / rho;
                    let q = Vector3::new(b.x + d.x * s, b.y + d.y * s, b.z + z);
                    (q, Vector3::new(-d.x / rho, -d.y / rho, 0.0))
                } else {
                    (Vector3::new(b.x + radius, b.y, b.z + z), -Vector3::x())
                }
            }
        }
    }

    /// Distance from `p` to the surface, its unit normal (surface towards `p`) and the closest
    /// point. For a plane the distance is signed (negative behind it).
    pub fn probe(&self, p: &Vector3<f64>) -> WallProbe {
        let (q, fallback) = self.closest_point(p);
        let d = p - q;
        let dist = d.norm();
        match self.shape {
            WallShape::Plane { normal, .. } => WallProbe {
                distance: d.dot(&normal),
                normal,
                point: q,
            },
            _ if dist > 1e-300 => WallProbe {
                distance: dist,
                normal: d / dist,
                point: q,
            },
            _ => WallProbe {
                distance: 0.0,
                normal: fallback,
                point: q,
            },
        }
    }

    /// Advances the wall's prescribed motion by `dt` \[s\].
    pub fn advance(&mut self, dt: f64) {
        self.offset += self.velocity * dt;
    }
}

/// The five fixed planes of a box open at the top: the floor z = 0 (friction
/// `floor_friction`) and the sides x = x0, x1 and y = y0, y1 (friction `side_friction`), all
/// facing inwards \[m\].
pub fn open_box(
    x: (f64, f64),
    y: (f64, f64),
    material: Material,
    floor_friction: f64,
    side_friction: f64,
) -> [Wall; 5] {
    let plane = |point: Vector3<f64>, normal: Vector3<f64>, friction: f64| {
        Wall::fixed(WallShape::Plane { point, normal }, material, friction)
    };
    [
        plane(Vector3::zeros(), Vector3::z(), floor_friction),
        plane(Vector3::new(x.0, 0.0, 0.0), Vector3::x(), side_friction),
        plane(Vector3::new(x.1, 0.0, 0.0), -Vector3::x(), side_friction),
        plane(Vector3::new(0.0, y.0, 0.0), Vector3::y(), side_friction),
        plane(Vector3::new(0.0, y.1, 0.0), -Vector3::y(), side_friction),
    ]
}

/// Result of [`Wall::probe`].
#[derive(Debug, Clone, Copy)]
pub struct WallProbe {
    /// Distance from the point to the surface \[m\].
    pub distance: f64,
    /// Unit normal from the surface towards the point.
    pub normal: Vector3<f64>,
    /// Closest surface point \[m\].
    pub point: Vector3<f64>,
}

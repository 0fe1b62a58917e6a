//! Export of a filled column to LAMMPS: a deck that reruns the lift and the rest of a
//! cylinder-lift test, from the state repose reaches at the end of its fill
//! ([`fill_test`](super::fill_test)).
//!
//! The files: `data.column` (`atom_style sphere`, one atom per sphere at its position, diameter
//! and a density that makes each body's spheres weigh the body's mass, and a `Molecules` section
//! with the body of each sphere, read into `fix property/atom mol`), `bodies.txt` (the `infile`
//! of `fix rigid/small`: per body the mass, centre of mass and space-frame inertia tensor of the
//! union of its spheres as repose integrates them, its velocity and angular momentum), `in.lift`
//! (walls, contact law, gravity, time step, the lift, the rest, the removal of spilled grains and
//! the final dump) and `README.txt`.
//!
//! The contact law is repose's (`dem::hertz_mindlin`) in LAMMPS' `pair_style granular` terms:
//! `hertz/material E e nu damping coeff_restitution tangential mindlin NULL x_t mu
//! limit_damping`. LAMMPS mixes one solid with itself, so E and nu are chosen to give repose's
//! E* = E / (2 (1 - nu^2)) and G* = E / (4 (2 - nu)(1 + nu)) of each pair (grain-grain and
//! grain-wall alike); `coeff_restitution` damps with the Tsuji form repose uses, with the
//! closed-form B = -ln e / sqrt(pi^2 + ln^2 e), so e is given as the value whose closed form is
//! repose's B (which realises the requested e without attraction); `limit_damping` keeps the
//! normal force non-negative as repose does; x_t = sqrt(4 G* / E*) makes the tangential damping
//! repose's 2 sqrt(5/6) B sqrt(8 G* sqrt(R* delta) m*).

use std::fmt::Write as _;
use std::path::Path;

use nalgebra::Matrix3;

use super::phases::{LIFT_CHECK_STEPS, REST_DURATION_S, SETTLE_CHECK_S};
use super::scene::{FilledColumn, REST_MAX_TIME_S, TestInputs};
use crate::dem::{ContactPair, EngineError, WallShape, WorldConfig};
use crate::material::Material;

/// File names of the export, in the output folder.
pub const LAMMPS_DATA_FILE: &str = "data.column";
/// The bodies' masses, centres and inertia, which the deck reads.
pub const LAMMPS_BODIES_FILE: &str = "bodies.txt";
/// The LAMMPS input deck.
pub const LAMMPS_INPUT_FILE: &str = "in.lift";
/// What the export is and how to run it.
pub const LAMMPS_README_FILE: &str = "README.txt";
/// What the deck writes: the final spheres (`x,y,z,r` \[m\], what `repose measure --spheres`
/// reads) and the bodies' masses as LAMMPS holds them at the start.
pub const LAMMPS_SPHERES_OUT: &str = "spheres.csv";
/// The bodies' masses as LAMMPS holds them at the start.
pub const LAMMPS_BODIES_OUT: &str = "bodies_lammps.txt";

/// One repose contact pair in the terms of LAMMPS' `granular` model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LammpsContact {
    /// Young's modulus \[Pa\] and Poisson's ratio [-] whose same-solid mixing gives the pair's
    /// E* and G*.
    pub youngs_pa: f64,
    /// Poisson's ratio [-].
    pub poisson: f64,
    /// The e given to `damping coeff_restitution`: the one whose closed-form damping ratio
    /// -ln e / sqrt(pi^2 + ln^2 e) is the pair's B [-]: below the requested e, since the
    /// closed form realises e only when the force may turn attractive, and `limit_damping`
    /// (as repose) forbids that. With it LAMMPS realised 0.89999 for e = 0.9 (given 0.89789).
    pub restitution: f64,
    /// Tangential over normal damping coefficient, sqrt(4 G* / E*) [-].
    pub tangential_damping: f64,
    /// Coulomb friction coefficient [-].
    pub friction: f64,
}

impl LammpsContact {
    /// The LAMMPS parameters of `pair`; an error when its damping ratio B is 1 or more (no e
    /// has that closed form: restitution below about 0.04).
    pub fn from_pair(pair: &ContactPair) -> Result<Self, EngineError> {
        let b = pair.damping;
        if b >= 1.0 {
            return Err(EngineError::InvalidInput(format!(
                "restitution {}: its damping ratio {b} has no closed-form restitution in LAMMPS",
                pair.restitution
            )));
        }
        // E*/G* = 2 (2 - nu) / (1 - nu) for one solid with itself, solved for nu.
        let ratio = pair.e_star / pair.g_star;
        let poisson = (ratio - 4.0) / (ratio - 2.0);
        Ok(Self {
            youngs_pa: 2.0 * (1.0 - poisson * poisson) * pair.e_star,
            poisson,
            restitution: (-std::f64::consts::PI * b / (1.0 - b * b).sqrt()).exp(),
            tangential_damping: (4.0 * pair.g_star / pair.e_star).sqrt(),
            friction: pair.friction,
        })
    }

    /// The model's words in `pair_coeff` and `fix wall/gran/region ... granular`.
    pub fn model(&self) -> String {
        format!(
            "hertz/material {:e} {:e} {:e} damping coeff_restitution tangential mindlin NULL \
             {:e} {:e} limit_damping",
            self.youngs_pa, self.restitution, self.poisson, self.tangential_damping, self.friction
        )
    }
}

/// The files of a LAMMPS export, as text.
#[derive(Debug, Clone, PartialEq)]
pub struct LammpsDeck {
    /// `data.column`: the spheres (atoms) and their bodies (molecules).
    pub data: String,
    /// `bodies.txt`: per body mass, centre of mass, inertia, velocity, angular momentum.
    pub bodies: String,
    /// `in.lift`: the input deck.
    pub input: String,
    /// `README.txt`: how to run it, what each file is.
    pub readme: String,
}

impl LammpsDeck {
    /// The deck of `column`, filled for `inputs` on `material`; an error for bodies of one
    /// sphere (LAMMPS' rigid bodies need two) or a damping it cannot express.
    pub fn new(
        column: &FilledColumn,
        inputs: &TestInputs,
        material: &Material,
    ) -> Result<Self, EngineError> {
        let world = &column.world;
        let bodies = world.bodies();
        let spheres = world.spheres();
        if bodies.sphere_count.contains(&1) {
            return Err(EngineError::InvalidInput(
                "export: LAMMPS' fix rigid/small needs two or more spheres per body; a column \
                 of single spheres (--particles spheres, --spheres-per-clump 1) is not exported"
                    .to_string(),
            ));
        }
        let grain = LammpsContact::from_pair(world.particle_pair())?;
        let plate = LammpsContact::from_pair(world.wall_pair(column.plate))?;
        let shell = LammpsContact::from_pair(world.wall_pair(column.shell))?;
        let WallShape::CylinderShell { base, .. } = world.walls()[column.shell].shape else {
            return Err(EngineError::InvalidInput(
                "export: the column's shell is not a cylindrical shell".to_string(),
            ));
        };
        let shell_base = base.z + world.walls()[column.shell].offset.z;
        let reach = bodies.reach.iter().copied().fold(0.0, f64::max);
        let r_max = spheres.radius.iter().copied().fold(0.0, f64::max);
        let dt = world.time_step();
        let plate_r = column.plate_radius_m;
        let fmt_err = |e: std::fmt::Error| EngineError::InvalidInput(format!("export: {e}"));

        // Atoms: the spheres, each body's at a density that makes them weigh its mass.
        let half = plate_r + 4.0 * reach;
        let (z_lo, z_hi) = (
            -4.0 * reach,
            shell_base + column.shell_height_m + 2.0 * reach,
        );
        let mut data = String::new();
        writeln!(
            data,
            "# repose {} filled column: {} clumps of {} ({} spheres), SI units\n\n{} atoms\n1 \
             atom types\n\n{:e} {:e} xlo xhi\n{:e} {:e} ylo yhi\n{:e} {:e} zlo zhi\n\nAtoms # \
             sphere\n",
            env!("CARGO_PKG_VERSION"),
            bodies.len(),
            material.definition.name,
            spheres.len(),
            spheres.len(),
            -half,
            half,
            -half,
            half,
            z_lo,
            z_hi
        )
        .map_err(fmt_err)?;
        for b in 0..bodies.len() {
            let range = sphere_range(bodies, b);
            let volume: f64 = spheres.radius[range.clone()]
                .iter()
                .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3))
                .sum();
            let density = bodies.mass[b] / volume;
            for s in range {
                let p = spheres.position[s];
                writeln!(
                    data,
                    "{} 1 {:e} {:e} {:e} {:e} {:e}",
                    s + 1,
                    2.0 * spheres.radius[s],
                    density,
                    p.x,
                    p.y,
                    p.z
                )
                .map_err(fmt_err)?;
            }
        }
        writeln!(data, "\nMolecules\n").map_err(fmt_err)?;
        for s in 0..spheres.len() {
            writeln!(data, "{} {}", s + 1, spheres.body[s] + 1).map_err(fmt_err)?;
        }

        // Bodies: the union's mass properties, the inertia turned into the space frame.
        let mut body_file = format!(
            "# repose {}: per body (molecule ID) mass [kg], centre of mass x y z [m], inertia \
             about it in the space frame ixx iyy izz ixy ixz iyz [kg m^2], velocity [m/s], \
             angular momentum [kg m^2/s], image flags\n{}\n",
            env!("CARGO_PKG_VERSION"),
            bodies.len()
        );
        for b in 0..bodies.len() {
            let r = bodies.rotation[b];
            let i: Matrix3<f64> = r * Matrix3::from_diagonal(&bodies.inertia[b]) * r.transpose();
            let (x, v, l) = (
                bodies.position[b],
                bodies.velocity[b],
                bodies.angular_momentum[b],
            );
            writeln!(
                body_file,
                "{} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} \
                 {:e} 0 0 0",
                b + 1,
                bodies.mass[b],
                x.x,
                x.y,
                x.z,
                i[(0, 0)],
                i[(1, 1)],
                i[(2, 2)],
                i[(0, 1)],
                i[(0, 2)],
                i[(1, 2)],
                v.x,
                v.y,
                v.z,
                l.x,
                l.y,
                l.z
            )
            .map_err(fmt_err)?;
        }

        let f = &inputs.fidelity;
        let check_steps = (SETTLE_CHECK_S / dt).ceil().max(1.0) as u64;
        // repose ends a window once it spans REST_DURATION_S within half a step.
        let window_checks = ((REST_DURATION_S - 0.5 * dt) / (check_steps as f64 * dt))
            .ceil()
            .max(1.0) as u64;
        let window_s = window_checks as f64 * check_steps as f64 * dt;
        let rest_windows = (REST_MAX_TIME_S / window_s).ceil() as u64;
        let lift_chunks = (column.shell_height_m
            / (f.lift_speed_m_s * LIFT_CHECK_STEPS as f64 * dt))
            .ceil() as u64
            + 1;
        let gravity = -WorldConfig::default().gravity.z;
        let d50 = inputs.measure.grain_diameter_m;
        let input = format!(
            include_str!("export_lammps_deck.in"),
            version = env!("CARGO_PKG_VERSION"),
            material = material.definition.name,
            friction_deg = inputs.friction_deg,
            seed = inputs.seed,
            restitution = inputs.restitution,
            dt = dt,
            lift_speed = f.lift_speed_m_s,
            rest_speed = f.rest_speed_m_s,
            rest_travel = f.rest_speed_m_s * window_s,
            window_s = window_s,
            check_steps = check_steps,
            check_s = SETTLE_CHECK_S,
            window_checks = window_checks,
            rest_windows = rest_windows,
            rest_max_s = REST_MAX_TIME_S,
            lift_check = LIFT_CHECK_STEPS,
            lift_chunks = lift_chunks,
            plate_r = plate_r,
            plate_thickness_neg = -reach,
            cyl_r = column.cylinder_radius_m,
            shell_base = shell_base,
            shell_h = column.shell_height_m,
            cut_z = -2.0 * reach,
            cut_r = plate_r + 2.0 * reach,
            cut_z_rim = -reach,
            skin = 0.25 * r_max,
            ghost = 2.0 * reach + 0.25 * r_max,
            gravity = gravity,
            grain_model = grain.model(),
            plate_model = plate.model(),
            shell_model = shell.model(),
            data_file = LAMMPS_DATA_FILE,
            bodies_file = LAMMPS_BODIES_FILE,
            spheres_out = LAMMPS_SPHERES_OUT,
            bodies_out = LAMMPS_BODIES_OUT,
        );
        let readme = format!(
            include_str!("export_lammps_readme.txt"),
            version = env!("CARGO_PKG_VERSION"),
            material = material.definition.name,
            friction_deg = inputs.friction_deg,
            seed = inputs.seed,
            bodies = bodies.len(),
            spheres = spheres.len(),
            mass = bodies.mass.iter().sum::<f64>(),
            dt = dt,
            d50 = d50,
            plate_d_mm = 2e3 * plate_r,
            lift_check = LIFT_CHECK_STEPS,
            window_s = window_s,
            rest_max_s = REST_MAX_TIME_S,
            input_file = LAMMPS_INPUT_FILE,
            data_file = LAMMPS_DATA_FILE,
            bodies_file = LAMMPS_BODIES_FILE,
            spheres_out = LAMMPS_SPHERES_OUT,
            bodies_out = LAMMPS_BODIES_OUT,
        );
        Ok(Self {
            data,
            bodies: body_file,
            input,
            readme,
        })
    }

    /// Writes the four files into `dir` (created when missing).
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        std::fs::create_dir_all(dir)?;
        for (name, text) in [
            (LAMMPS_DATA_FILE, &self.data),
            (LAMMPS_BODIES_FILE, &self.bodies),
            (LAMMPS_INPUT_FILE, &self.input),
            (LAMMPS_README_FILE, &self.readme),
        ] {
            std::fs::write(dir.join(name), text)?;
        }
        Ok(())
    }
}

/// The spheres of body `b`, as indices into the world's spheres.
fn sphere_range(bodies: &crate::dem::Bodies, b: usize) -> std::ops::Range<usize> {
    let first = bodies.first_sphere[b] as usize;
    first..first + bodies.sphere_count[b] as usize
}

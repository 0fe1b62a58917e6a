//! The lab's double pendulum in the engine (paper section 3.2, after Hlosta et al. 2018): two
//! rigid clumps hang on strings from pivots on one axis (y), B at rest and A released from
//! `release_deg`; the centre-of-mass velocities just before the first contact and just after
//! the last separation are read as the lab's tracking reads them, and e follows from Eqs. 2-4
//! with the code that reads the lab's records ([`crate::material::evaluate`]).
//!
//! The strings ([`Tether`]) hold the centres of mass, so the grains turn freely on them; the
//! grains hang touching at rest, as the lab's do, so A meets B at the bottom of its swing,
//! where both strings are vertical and the impact is horizontal (along x).
//!
//! Pure computation: no I/O, no service.

mod calibrate;
mod campaign;

pub use calibrate::{
    ContactEProblem, MAX_CONTACT_E, RestitutionCalibration, RestitutionPoint,
    calibrate_restitution, contact_e_problems,
};
pub use campaign::{
    CampaignGrain, DEFAULT_IMPACTS, MAX_IMPACTS, PENDULUM_GRAINS, PendulumCampaign, PendulumRun,
    draw_grains, grain_shapes, impacts_between, run_campaign, run_pendulum, solid_of,
};

use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;

use crate::dem::{ClumpTemplate, EngineError, Material as Solid, Tether, World, WorldConfig};
use crate::material::{PendulumRecord, PendulumResult, evaluate};

/// How the pendulum is built and run. The apparatus' dimensions are not in the sources this
/// project has (the paper cites Hlosta et al. 2018 without them): the defaults are chosen,
/// strings of 0.5 m and a release at 15 deg, an impact at 0.58 m/s, the order of the grains'
/// speeds in the cylinder-lift flow.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PendulumSetup {
    /// Pivot to centre of mass \[m\].
    pub string_length_m: f64,
    /// A's string from the vertical at release \[deg\].
    pub release_deg: f64,
    /// Where on its swing A's simulation starts, its string from the vertical \[deg\], at the
    /// speed the release gives there (the swing before is a pendulum's alone: no contact, and
    /// no torque on a grain hung by its centre of mass); `release_deg` simulates the whole swing.
    /// From 1 deg, each of 200 impacts of M2's grains read e within 0.0005 of the whole
    /// swing's, 13.6x faster (BENCHMARKS.md 11.3).
    pub start_deg: f64,
    /// The contact law's coefficient of restitution [-] and friction angle \[deg\].
    pub restitution: f64,
    /// The contact law's friction angle \[deg\].
    pub friction_deg: f64,
    /// The time step as a fraction of the engine's stable limit ([`World::auto_time_step`]).
    /// A sphere pair's e is read within 0.25% at 0.025 whatever the step the contact begins
    /// on, and within 2.4% at 0.2 (e 0.5; BENCHMARKS.md 11.3): the impact is the whole scene.
    pub time_step_fraction: f64,
    /// How long after a separation without a new contact the impact counts as over \[s\]: a
    /// turning clump can strike again.
    pub quiet_after_s: f64,
    /// Largest angle of a grain's velocity out of the swing plane (x, z) after the impact for
    /// the impact to count, the lab's plane condition \[deg\].
    pub max_out_of_plane_deg: f64,
    /// Largest share of the approach's kinetic energy that the two grains carry away as
    /// rotation for the impact to count, the central-impact condition [-]; 1 keeps every
    /// impact. A grain seen spinning after the impact was struck off its centre, and an
    /// eccentric impact reads far below the contact law's e (BENCHMARKS.md 11.3); the lab's
    /// tracking sees the spin where it cannot see the lever arm. The paper states only the
    /// plane condition: 0.02 is this project's choice, the share under which M2's clumps read
    /// the contact law's e with the lab's spread (BENCHMARKS.md 11.1).
    pub max_spin_share: f64,
}

impl Default for PendulumSetup {
    fn default() -> Self {
        Self {
            string_length_m: 0.5,
            release_deg: 15.0,
            start_deg: 1.0,
            restitution: 0.9,
            friction_deg: 30.0,
            time_step_fraction: 0.025,
            quiet_after_s: 0.01,
            max_out_of_plane_deg: 5.0,
            max_spin_share: 0.02,
        }
    }
}

/// One grain on its string: a template at `scale_m` (the template's lengths times it, \[m\])
/// turned by `orientation` from its principal frame.
#[derive(Debug, Clone, Copy)]
pub struct PendulumGrain<'a> {
    /// The clump template.
    pub template: &'a ClumpTemplate,
    /// Factor from the template's lengths to metres.
    pub scale_m: f64,
    /// Rotation of the grain from its template's principal frame.
    pub orientation: UnitQuaternion<f64>,
}

/// What one simulated impact gave, read as the lab reads its impacts.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimulatedImpact {
    /// Mass of grain A, the striker \[kg\].
    pub m_a_kg: f64,
    /// Mass of grain B, the struck grain \[kg\].
    pub m_b_kg: f64,
    /// Centre-of-mass velocities just before the first contact and just after the last
    /// separation [m/s].
    pub v_a_before_m_s: [f64; 3],
    /// B's centre-of-mass velocity just before the first contact [m/s].
    pub v_b_before_m_s: [f64; 3],
    /// A's centre-of-mass velocity just after the last separation [m/s].
    pub v_a_after_m_s: [f64; 3],
    /// B's centre-of-mass velocity just after the last separation [m/s].
    pub v_b_after_m_s: [f64; 3],
    /// From the first contact to the last separation \[s\], and the separate contacts in it.
    pub contact_duration_s: f64,
    /// Separate contacts between the first contact and the last separation.
    pub contacts: usize,
    /// The larger of the two grains' velocity angles out of the swing plane after \[deg\].
    pub out_of_plane_deg: f64,
    /// The first contact's lever arm: the larger distance of the two centres of mass from the
    /// line of its normal through its point \[m\]; 0 for a central impact, as two spheres' is.
    pub lever_arm_m: f64,
    /// Kinetic energy of translation before, and of translation and of rotation after \[J\].
    pub translational_before_j: f64,
    /// Kinetic energy of translation after \[J\].
    pub translational_after_j: f64,
    /// Kinetic energy of rotation after \[J\].
    pub rotational_after_j: f64,
    /// The engine's mechanical energy (kinetic, gravity, contacts, strings) lost from just
    /// before the first contact to just after the last separation \[J\].
    pub dissipated_j: f64,
    /// The record the lab would have written (the velocities' x components), and what the
    /// lab's evaluation makes of it.
    pub record: PendulumRecord,
    /// The lab's evaluation of `record` (Eqs. 2-4).
    pub result: PendulumResult,
    /// The lab's record filters, its plane condition and the central-impact condition
    /// ([`PendulumSetup::max_spin_share`]) all pass.
    pub accepted: bool,
}

/// Longest swing simulated before A must have struck B, in quarter periods of the small-angle
/// pendulum [-].
const SWING_QUARTERS: f64 = 3.0;

/// Standard gravity [m/s^2].
const G: f64 = 9.81;

/// Simulates one impact of `a` released against `b` at rest, both of `solid`.
pub fn simulate_impact(
    solid: Solid,
    setup: &PendulumSetup,
    a: PendulumGrain,
    b: PendulumGrain,
) -> Result<SimulatedImpact, EngineError> {
    validate(setup)?;
    let config = WorldConfig {
        gravity: Vector3::new(0.0, 0.0, -G),
        ..WorldConfig::default()
    };
    let mu = setup.friction_deg.to_radians().tan();
    let mut world = World::new(solid, mu, setup.restitution, config)?;
    let length = setup.string_length_m;
    // B hangs with its centre at the origin; A's pivot is as far left as makes them touch.
    let reach = touching_offset(&a, &b);
    let (pivot_a, pivot_b) = (
        Vector3::new(-reach, 0.0, length),
        Vector3::new(0.0, 0.0, length),
    );
    let (theta, start) = (setup.release_deg.to_radians(), setup.start_deg.to_radians());
    let start_a = pivot_a + length * Vector3::new(-start.sin(), 0.0, -start.cos());
    let speed = (2.0 * G * length * (start.cos() - theta.cos()))
        .max(0.0)
        .sqrt();
    let zero = Vector3::zeros();
    let velocity_a = speed * Vector3::new(start.cos(), 0.0, -start.sin());
    let ia = world.add_body(
        a.template,
        0,
        a.scale_m,
        start_a,
        a.orientation,
        velocity_a,
        zero,
    );
    let ib = world.add_body(
        b.template,
        1,
        b.scale_m,
        Vector3::zeros(),
        b.orientation,
        zero,
        zero,
    );
    let impact_speed = (2.0 * G * length * (1.0 - theta.cos())).sqrt();
    let estimate = world.auto_time_step(impact_speed, setup.time_step_fraction)?;
    let dt = estimate.dt_s;
    let masses = (world.bodies().mass[ia], world.bodies().mass[ib]);
    world.tether(ia, Tether::for_body(pivot_a, length, masses.0, dt)?)?;
    world.tether(ib, Tether::for_body(pivot_b, length, masses.1, dt)?)?;

    let quarter = 0.5 * std::f64::consts::PI * (length / G).sqrt();
    let swing_steps = (SWING_QUARTERS * quarter / dt).ceil() as u64;
    let velocities = |w: &World| (w.bodies().velocity[ia], w.bodies().velocity[ib]);
    let touching = |w: &World| w.contact_count().0 > 0;
    // Up to the first contact: the velocities of the step before it.
    let mut before = (velocities(&world), world.mechanical_energy());
    let mut steps = 0;
    while !touching(&world) {
        before = (velocities(&world), world.mechanical_energy());
        world.step()?;
        steps += 1;
        if steps > swing_steps {
            return Err(EngineError::InvalidInput(format!(
                "the pendulum: A did not reach B within {:.2} s of its release",
                SWING_QUARTERS * quarter
            )));
        }
    }
    let first_contact = world.time() - dt;
    let lever_arm_m = lever_arm(&world, ia, ib);
    // Until no contact for `quiet_after_s`: the velocities at the last separation.
    let quiet_steps = (setup.quiet_after_s / dt).ceil() as u64;
    let limit = steps + swing_steps;
    let (mut contacts, mut in_contact, mut quiet) = (1, true, 0);
    let mut after = (velocities(&world), world.mechanical_energy(), world.time());
    while quiet < quiet_steps {
        world.step()?;
        steps += 1;
        let now = touching(&world);
        if now && !in_contact {
            contacts += 1;
        }
        if !now && in_contact {
            after = (velocities(&world), world.mechanical_energy(), world.time());
        }
        quiet = if now { 0 } else { quiet + 1 };
        in_contact = now;
        if steps > limit {
            return Err(EngineError::InvalidInput(
                "the pendulum: the grains did not part".to_string(),
            ));
        }
    }
    let ((va0, vb0), e0) = before;
    let ((va1, vb1), e1, last_separation) = after;
    Ok(read_impact(
        setup,
        (masses, [va0, vb0, va1, vb1]),
        (rotational_energy(&world, [ia, ib]), lever_arm_m),
        (e0 - e1, last_separation - first_contact, contacts),
    ))
}

/// The larger distance of the two bodies' centres of mass from the line of the deepest
/// touching sphere pair's normal through its contact point \[m\] (0 when none touches).
fn lever_arm(world: &World, ia: usize, ib: usize) -> f64 {
    let (s, b) = (world.spheres(), world.bodies());
    let of = |body: usize| (0..s.position.len()).filter(move |&k| s.body[k] as usize == body);
    let mut deepest = (0.0, 0.0);
    for i in of(ia) {
        for j in of(ib) {
            let d = s.position[j] - s.position[i];
            let gap = d.norm();
            let overlap = s.radius[i] + s.radius[j] - gap;
            if overlap > deepest.0 {
                let normal = d / gap;
                let point = s.position[i] + normal * (s.radius[i] - 0.5 * overlap);
                let arm = |body: usize| (b.position[body] - point).cross(&normal).norm();
                deepest = (overlap, arm(ia).max(arm(ib)));
            }
        }
    }
    deepest.1
}

/// Rotational kinetic energy of the bodies now \[J\]: their kinetic energy less that of their
/// centres' translation. Read once the impact is over: no torque acts between the
/// separation and now (the strings hold the centres, gravity acts there).
fn rotational_energy(world: &World, bodies: [usize; 2]) -> f64 {
    let b = world.bodies();
    bodies
        .iter()
        .map(|&i| b.kinetic_energy(i) - 0.5 * b.mass[i] * b.velocity[i].norm_squared())
        .sum()
}

fn read_impact(
    setup: &PendulumSetup,
    ((ma, mb), [va0, vb0, va1, vb1]): ((f64, f64), [Vector3<f64>; 4]),
    (rotational_after_j, lever_arm_m): (f64, f64),
    (dissipated_j, contact_duration_s, contacts): (f64, f64, usize),
) -> SimulatedImpact {
    let out_of_plane = |v: Vector3<f64>| {
        let norm = v.norm();
        if norm > 0.0 {
            (v.y.abs() / norm).asin().to_degrees()
        } else {
            0.0
        }
    };
    let out_of_plane_deg = out_of_plane(va1).max(out_of_plane(vb1));
    let translational = |m: f64, v: Vector3<f64>| 0.5 * m * v.norm_squared();
    let record = PendulumRecord {
        m_a_kg: ma,
        m_b_kg: mb,
        v_a_before_m_s: va0.x,
        v_b_before_m_s: vb0.x,
        v_a_after_m_s: va1.x,
        v_b_after_m_s: vb1.x,
    };
    let result = evaluate(&record);
    let translational_before_j = translational(ma, va0) + translational(mb, vb0);
    let accepted = result.accepted
        && out_of_plane_deg <= setup.max_out_of_plane_deg
        && rotational_after_j <= setup.max_spin_share * translational_before_j;
    SimulatedImpact {
        m_a_kg: ma,
        m_b_kg: mb,
        v_a_before_m_s: va0.into(),
        v_b_before_m_s: vb0.into(),
        v_a_after_m_s: va1.into(),
        v_b_after_m_s: vb1.into(),
        contact_duration_s,
        contacts,
        out_of_plane_deg,
        lever_arm_m,
        translational_before_j,
        translational_after_j: translational(ma, va1) + translational(mb, vb1),
        rotational_after_j,
        dissipated_j,
        record,
        result,
        accepted,
    }
}

/// How far left of B's centre A's centre sits when the two, as hung, just touch \[m\]: the
/// largest shift along x at which a sphere of A meets a sphere of B.
fn touching_offset(a: &PendulumGrain, b: &PendulumGrain) -> f64 {
    let spheres = |g: &PendulumGrain| -> Vec<(Vector3<f64>, f64)> {
        g.template
            .spheres
            .iter()
            .map(|s| (g.orientation * (s.centre * g.scale_m), s.radius * g.scale_m))
            .collect()
    };
    let (sa, sb) = (spheres(a), spheres(b));
    let mut reach = 0.0f64;
    for (ca, ra) in &sa {
        for (cb, rb) in &sb {
            let lateral = (cb.y - ca.y).powi(2) + (cb.z - ca.z).powi(2);
            let sum = (ra + rb).powi(2);
            if lateral < sum {
                reach = reach.max(ca.x - cb.x + (sum - lateral).sqrt());
            }
        }
    }
    reach
}

fn validate(setup: &PendulumSetup) -> Result<(), EngineError> {
    match setup.problems().first() {
        Some(p) => Err(EngineError::InvalidInput(format!(
            "pendulum {}: {}",
            p.field, p.rule
        ))),
        None => Ok(()),
    }
}

/// A field of a [`PendulumSetup`] out of its range.
#[derive(Debug, Clone, PartialEq)]
pub struct SetupProblem {
    /// The field, named as in the struct (`release_deg`).
    pub field: &'static str,
    /// Its value, in the field's unit.
    pub value: f64,
    /// The range it breaks, in words (`must be in (0, 60] deg`).
    pub rule: &'static str,
}

impl PendulumSetup {
    /// Every field out of its range, in the struct's order (none for a setup the engine
    /// runs), so that a caller names its own flag or request field.
    pub fn problems(&self) -> Vec<SetupProblem> {
        let rules: [(&'static str, f64, bool, &'static str); 9] = [
            (
                "string_length_m",
                self.string_length_m,
                self.string_length_m > 0.0 && self.string_length_m <= 10.0,
                "must be in (0, 10] m",
            ),
            (
                "release_deg",
                self.release_deg,
                self.release_deg > 0.0 && self.release_deg <= 60.0,
                "must be in (0, 60] deg",
            ),
            (
                "start_deg",
                self.start_deg,
                self.start_deg > 0.0 && self.start_deg <= self.release_deg,
                "must be in (0, release_deg] deg",
            ),
            (
                "restitution",
                self.restitution,
                self.restitution > 0.0 && self.restitution <= 1.0,
                "must be in (0, 1]",
            ),
            (
                "friction_deg",
                self.friction_deg,
                (0.0..90.0).contains(&self.friction_deg),
                "must be in [0, 90) deg",
            ),
            (
                "time_step_fraction",
                self.time_step_fraction,
                self.time_step_fraction > 0.0 && self.time_step_fraction <= 1.0,
                "must be in (0, 1]",
            ),
            (
                "quiet_after_s",
                self.quiet_after_s,
                self.quiet_after_s > 0.0 && self.quiet_after_s <= 1.0,
                "must be in (0, 1] s",
            ),
            (
                "max_out_of_plane_deg",
                self.max_out_of_plane_deg,
                (0.0..=90.0).contains(&self.max_out_of_plane_deg),
                "must be in [0, 90] deg",
            ),
            (
                "max_spin_share",
                self.max_spin_share,
                (0.0..=1.0).contains(&self.max_spin_share),
                "must be in [0, 1]",
            ),
        ];
        rules
            .into_iter()
            .filter(|(_, _, ok, _)| !ok)
            .map(|(field, value, _, rule)| SetupProblem { field, value, rule })
            .collect()
    }
}

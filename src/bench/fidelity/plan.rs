//! The settings of each plan: which knobs the report compares, the reference first.

use serde::Serialize;

use crate::deposit::Fidelity;

/// How much the report runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FidelityMode {
    /// A reduced scene (8% of the fill: 6% is too little to heap on every seed) at the cheap
    /// knobs of [`QUICK_BASE`] as the reference, and one knob at a time moved to its default
    /// (stiffer, slower lift), to a finer step (0.2, the default before BENCHMARKS.md 5.5) or
    /// further (fewer spheres, higher rest threshold, freezing): minutes, to rerun after every
    /// engine change.
    Quick,
    /// The real stiffness (stiffness scale 1) at time step 0.2 as the reference, everything
    /// else at the defaults; against it the defaults, and the defaults with one knob changed
    /// (stiffness, time step, spheres per clump, fill, lift, rest threshold, freezing) or three
    /// at once, on a larger fill: every row's change is what that setting would cost a
    /// calibration against the real material stiffness. Only the reference pays the real
    /// stiffness's steps (3.2x those of 1e-1 per simulated second); a reference strict in every
    /// knob would make every row pay them.
    Full,
    /// The default stiffness against a 10x stiffer reference, everything else at the defaults,
    /// on the full plan's fill: the stiffness check of the scene's defaults, which needs many
    /// seeds (run it with `--resume` across sessions).
    Stiffness,
    /// The full plan's reference (the real stiffness) against the defaults alone, on its fill:
    /// the seeds the real stiffness's error needs, without the full plan's other rows; its
    /// tests are the full plan's, shared through `--resume` in one folder.
    RealStiffness,
    /// The defaults as the reference against the shortcuts that could replace them (freezing,
    /// a faster lift, a higher rest threshold), on the full plan's fill,
    /// for many seeds; its reference tests are the stiffness plan's "the defaults", shared
    /// through `--resume` in one folder.
    Candidates,
}

/// The quick plan's reference: the cheapest combination of the first quick report (a tenth of
/// the default stiffness, the default time step, four times the lift speed: 87% fewer steps
/// than the defaults of then, whose time step was half as long, BENCHMARKS.md A.4).
pub const QUICK_BASE: Fidelity = Fidelity {
    stiffness_scale: 1e-3,
    time_step_fraction: 0.4,
    fill_mass_fraction: 0.08,
    lift_speed_m_s: 0.2,
    rest_speed_m_s: 0.01,
    spheres_per_clump: None,
    sleep_speed_m_s: None,
    fill_candidates: crate::deposit::FILL_CANDIDATES,
};

/// The default time step fraction before BENCHMARKS.md 5.5, half today's: the full plan's
/// reference keeps it (finer than the defaults, and its tests of then are reused), and the
/// quick plan moves its step to it.
const FINER_TIME_STEP_FRACTION: f64 = 0.2;

/// `fidelity` at the material's own stiffness and [`FINER_TIME_STEP_FRACTION`] (the reference
/// of the full plan).
fn real_stiffness(fidelity: Fidelity) -> Fidelity {
    Fidelity {
        stiffness_scale: 1.0,
        time_step_fraction: FINER_TIME_STEP_FRACTION,
        ..fidelity
    }
}

/// One setting of the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Setting {
    /// What differs from the reference.
    pub label: String,
    /// The shortcuts the setting takes.
    pub fidelity: Fidelity,
}

/// The settings of `mode`, the reference first; `fill` replaces the mode's fill mass fraction
/// (quick 0.08, full 0.15) in every setting that does not vary it.
pub fn fidelity_plan(mode: FidelityMode, fill: Option<f64>) -> Vec<Setting> {
    let defaults = Fidelity::default();
    // The defaults at the many-seed plans' fill, which their settings share.
    let d = Fidelity {
        fill_mass_fraction: fill.unwrap_or(0.15),
        ..defaults
    };
    let mut settings = Vec::new();
    let mut add = |label: String, fidelity: Fidelity| settings.push(Setting { label, fidelity });
    match mode {
        FidelityMode::Stiffness => {
            add(
                format!("reference: stiffness_scale {:e}", 10.0 * d.stiffness_scale),
                Fidelity {
                    stiffness_scale: 10.0 * d.stiffness_scale,
                    ..d
                },
            );
            add("the defaults".into(), d);
        }
        FidelityMode::RealStiffness => {
            add("reference: stiffness_scale 1".into(), real_stiffness(d));
            add("the defaults".into(), d);
        }
        FidelityMode::Candidates => {
            add("reference: the defaults".into(), d);
            add(
                "sleep_speed_m_s 0.005".into(),
                Fidelity {
                    sleep_speed_m_s: Some(0.005),
                    ..d
                },
            );
            add(
                "lift_speed_m_s 0.2".into(),
                Fidelity {
                    lift_speed_m_s: 0.2,
                    ..d
                },
            );
            add(
                "rest_speed_m_s 0.02".into(),
                Fidelity {
                    rest_speed_m_s: 0.02,
                    ..d
                },
            );
        }
        FidelityMode::Quick => {
            let r = Fidelity {
                fill_mass_fraction: fill.unwrap_or(0.08),
                ..QUICK_BASE
            };
            add("reference".into(), r);
            add(
                format!("stiffness_scale {:e}", defaults.stiffness_scale),
                Fidelity {
                    stiffness_scale: defaults.stiffness_scale,
                    ..r
                },
            );
            add(
                format!("time_step_fraction {FINER_TIME_STEP_FRACTION}"),
                Fidelity {
                    time_step_fraction: FINER_TIME_STEP_FRACTION,
                    ..r
                },
            );
            for n in [4, 1] {
                add(
                    format!("spheres_per_clump {n}"),
                    Fidelity {
                        spheres_per_clump: Some(n),
                        ..r
                    },
                );
            }
            add(
                format!("lift_speed_m_s {}", defaults.lift_speed_m_s),
                Fidelity {
                    lift_speed_m_s: defaults.lift_speed_m_s,
                    ..r
                },
            );
            add(
                "rest_speed_m_s 0.02".into(),
                Fidelity {
                    rest_speed_m_s: 0.02,
                    ..r
                },
            );
            add(
                "sleep_speed_m_s 0.005".into(),
                Fidelity {
                    sleep_speed_m_s: Some(0.005),
                    ..r
                },
            );
        }
        FidelityMode::Full => {
            add("reference".into(), real_stiffness(d));
            add("the defaults".into(), d);
            let mut knob = |label: String, fidelity: Fidelity| {
                add(format!("the defaults + {label}"), fidelity)
            };
            for k in [1e-1, 1e-3] {
                knob(
                    format!("stiffness_scale {k:e}"),
                    Fidelity {
                        stiffness_scale: k,
                        ..d
                    },
                );
            }
            for dt in [0.05, 0.1, FINER_TIME_STEP_FRACTION] {
                knob(
                    format!("time_step_fraction {dt}"),
                    Fidelity {
                        time_step_fraction: dt,
                        ..d
                    },
                );
            }
            for n in [4, 2, 1] {
                knob(
                    format!("spheres_per_clump {n}"),
                    Fidelity {
                        spheres_per_clump: Some(n),
                        ..d
                    },
                );
            }
            let half = 0.5 * d.fill_mass_fraction;
            knob(
                format!("fill_mass_fraction {half}"),
                Fidelity {
                    fill_mass_fraction: half,
                    ..d
                },
            );
            for v in [0.1, 0.2] {
                knob(
                    format!("lift_speed_m_s {v}"),
                    Fidelity {
                        lift_speed_m_s: v,
                        ..d
                    },
                );
            }
            for v in [0.005, 0.02] {
                knob(
                    format!("rest_speed_m_s {v}"),
                    Fidelity {
                        rest_speed_m_s: v,
                        ..d
                    },
                );
            }
            knob(
                "sleep_speed_m_s 0.005".into(),
                Fidelity {
                    sleep_speed_m_s: Some(0.005),
                    ..d
                },
            );
            knob(
                "stiffness 1e-3 + lift 0.2 + 4 spheres".into(),
                Fidelity {
                    stiffness_scale: 1e-3,
                    lift_speed_m_s: 0.2,
                    spheres_per_clump: Some(4),
                    ..d
                },
            );
        }
    }
    settings
}

//! Synthetic responses with a known answer, to measure what the calibration claims without a
//! DEM run: how often its interval covers the true friction angle, and how many runs the
//! adaptive design needs against the fixed design it replaced (BENCHMARKS.md A.5).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::Serialize;

use super::analysis::{Calibration, CalibrationSettings, calibrate};
use super::objective::{LabTarget, Objective};
use super::plan::{
    DesignSettings, StopReason, design_points, round_friction, run_design, step_runs,
};
use super::summary::RunAngles;
use crate::material::DepositTest;

/// a + b (1 - exp(-(phi - phi0) / tau)) \[deg\]: a rise that levels off, as alpha1 and alpha2 do
/// with phi_mu (BENCHMARKS.md 8.3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Saturating {
    /// a: the angle at `start_deg` \[deg\].
    pub base_deg: f64,
    /// b: what the angle rises by as phi grows without bound \[deg\].
    pub rise_deg: f64,
    /// phi0: the friction angle the rise starts from \[deg\].
    pub start_deg: f64,
    /// tau: the friction angle over which the rise covers 1 - 1/e of `rise_deg` \[deg\].
    pub scale_deg: f64,
}

impl Saturating {
    /// The angle at friction angle `phi` \[deg\].
    pub fn eval(&self, phi: f64) -> f64 {
        self.base_deg + self.rise_deg * (1.0 - (-(phi - self.start_deg) / self.scale_deg).exp())
    }
}

/// The share of a test's variance a seed carries across friction angles, alpha1 and alpha2:
/// the mean correlation over 20 seeds at 10-40 deg at the smoke fidelity (BENCHMARKS.md 9.6),
/// the only fidelity it was measured at, taken for the others too.
pub const SMOKE_SEED_SHARE: (f64, f64) = (0.2, 0.4);

/// Mean responses and the seed noise of one test's mean angles about them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SyntheticResponse {
    /// The mean alpha1 of a test against the friction angle.
    pub alpha1: Saturating,
    /// The mean alpha2 of a test against the friction angle.
    pub alpha2: Saturating,
    /// Seed-to-seed standard deviation of a test's mean alpha1 and alpha2 \[deg\].
    pub sd_deg: (f64, f64),
    /// Their correlation [-].
    pub correlation: f64,
    /// The share of that variance a seed carries at every friction angle, for alpha1 and
    /// alpha2 [-]: a seed's grain population and start make its heaps alike across the range
    /// (BENCHMARKS.md 9.6).
    pub seed_share: (f64, f64),
}

impl SyntheticResponse {
    /// M2 at the defaults (15% fill, BENCHMARKS.md 8.3): alpha1 20.2 deg at 10 deg levelling
    /// off near 27, alpha2 20.3 levelling off near 23; seed sd 1.5 and 1.0 deg (the 97 default
    /// tests: 1.4 and 1.0), correlation 0.5.
    pub fn m2_like() -> Self {
        Self {
            alpha1: Saturating {
                base_deg: 20.2,
                rise_deg: 7.0,
                start_deg: 10.0,
                scale_deg: 7.0,
            },
            alpha2: Saturating {
                base_deg: 20.3,
                rise_deg: 2.8,
                start_deg: 10.0,
                scale_deg: 8.0,
            },
            sd_deg: (1.5, 1.0),
            correlation: 0.5,
            seed_share: SMOKE_SEED_SHARE,
        }
    }

    /// M2 at full size and the default fidelity, the bundled stones' clumps (BENCHMARKS.md 10.1
    /// and 13.4: the main job's six tests and the twin's two, fitted by least squares): alpha1
    /// 26.9 deg at 10 deg rising almost linearly to 38.5 at 45 (0.33 deg per deg), alpha2 20.8
    /// levelling off at 28 from 20 deg on. A test's sd: alpha1 1.7 deg, the least its eight
    /// directions' scatter in the twin's tests (4.8 deg, 13.4) allows a mean of eight, where the
    /// fit's residuals give 1.3 on 5 degrees of freedom; alpha2 1.0 deg (the residuals'). Their
    /// correlation, -0.31 here and 0.22 on M1's curve, is taken as 0.
    pub fn m2_full_size() -> Self {
        Self {
            alpha1: Saturating {
                base_deg: 26.85,
                rise_deg: 39.36,
                start_deg: 10.0,
                scale_deg: 99.75,
            },
            alpha2: Saturating {
                base_deg: 20.77,
                rise_deg: 7.28,
                start_deg: 10.0,
                scale_deg: 4.0,
            },
            sd_deg: (1.7, 1.0),
            correlation: 0.0,
            seed_share: SMOKE_SEED_SHARE,
        }
    }

    /// M1 at full size and the default fidelity (BENCHMARKS.md 10.2: 2 seeds at 10, 20, 30
    /// and 45 deg and the twin's 2 at 30, fitted by least squares): alpha1 21.3 deg at 10 deg
    /// levelling off at 29.0 from 20 deg, the knee's scale (here 4 deg) not resolved by the
    /// curve's 10 deg spacing; alpha2 19.9 rising to 26.9 on a scale of 10 deg. A test's sd
    /// 1.4 and 1.7 deg (the residuals' on 8 degrees of freedom), their correlation 0.22 (the
    /// curve's residuals, BENCHMARKS.md 9.4).
    pub fn m1_full_size() -> Self {
        Self {
            alpha1: Saturating {
                base_deg: 21.33,
                rise_deg: 7.64,
                start_deg: 10.0,
                scale_deg: 4.0,
            },
            alpha2: Saturating {
                base_deg: 19.92,
                rise_deg: 6.95,
                start_deg: 10.0,
                scale_deg: 9.95,
            },
            sd_deg: (1.4, 1.7),
            correlation: 0.22,
            seed_share: SMOKE_SEED_SHARE,
        }
    }

    /// M3 at full size and the default fidelity (BENCHMARKS.md 10.2: one seed at 10, 20 and
    /// 45 deg and the twin's 2 at 30): alpha1 24.2 deg at 10 deg levelling off at 35.3 from 20
    /// deg (the knee's scale taken as M1's, 4 deg); alpha2 22.1 rising to 28.4 on a scale of
    /// 6.8 deg. A test's sd: alpha1 1.8 deg (the residuals' on 3 degrees of freedom); alpha2 1.0
    /// deg, M2's, where M3's 5 tests give 0.3 on 2 degrees of freedom; correlation 0.
    pub fn m3_full_size() -> Self {
        Self {
            alpha1: Saturating {
                base_deg: 24.16,
                rise_deg: 11.16,
                start_deg: 10.0,
                scale_deg: 4.0,
            },
            alpha2: Saturating {
                base_deg: 22.08,
                rise_deg: 6.32,
                start_deg: 10.0,
                scale_deg: 6.75,
            },
            sd_deg: (1.8, 1.0),
            correlation: 0.0,
            seed_share: SMOKE_SEED_SHARE,
        }
    }

    /// The response of a study's command line: `m2-like` ([`Self::m2_like`]), `m1-full`,
    /// `m2-full` or `m3-full` ([`Self::m1_full_size`], [`Self::m2_full_size`],
    /// [`Self::m3_full_size`]).
    pub fn named(name: &str) -> Option<Self> {
        match name {
            "m2-like" => Some(Self::m2_like()),
            "m1-full" => Some(Self::m1_full_size()),
            "m2-full" => Some(Self::m2_full_size()),
            "m3-full" => Some(Self::m3_full_size()),
            _ => None,
        }
    }

    /// The mean alpha1 and alpha2 at friction angle `phi` \[deg\].
    pub fn mean(&self, phi: f64) -> (f64, f64) {
        (self.alpha1.eval(phi), self.alpha2.eval(phi))
    }

    /// One test at `phi` with `seed` of repetition `repetition`: its noise depends on all three
    /// only, so a design that revisits an angle draws the same runs, and the seed's shared part
    /// ([`Self::seed_share`]) on the seed and the repetition only.
    fn run(&self, phi: f64, seed: u64, repetition: u64) -> RunAngles {
        let normals = |key: u64| {
            let mut rng = ChaCha8Rng::seed_from_u64(key);
            let z1: f64 = StandardNormal.sample(&mut rng);
            let z2: f64 = StandardNormal.sample(&mut rng);
            let rho = self.correlation;
            (z1, rho * z1 + (1.0 - rho * rho).sqrt() * z2)
        };
        let seed_key = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (repetition << 40);
        let own = normals(phi.to_bits() ^ seed_key);
        let shared = normals(seed_key ^ 0x5EED_5EED_5EED_5EED);
        let mix =
            |share: f64, shared: f64, own: f64| share.sqrt() * shared + (1.0 - share).sqrt() * own;
        let (m1, m2) = self.mean(phi);
        let a1 = m1 + self.sd_deg.0 * mix(self.seed_share.0, shared.0, own.0);
        let a2 = m2 + self.sd_deg.1 * mix(self.seed_share.1, shared.1, own.1);
        RunAngles {
            friction_deg: phi,
            seed,
            alpha1_deg: vec![Some(a1); 8],
            alpha2_deg: vec![Some(a2); 8],
            alpha1_mean_deg: Some(a1),
            alpha2_mean_deg: Some(a2),
        }
    }

    fn runs(&self, planned: &[(f64, u64)], repetition: u64) -> Vec<RunAngles> {
        planned
            .iter()
            .map(|&(phi, seed)| self.run(phi, seed, repetition))
            .collect()
    }

    /// The lab of repetition `repetition` at the truth `phi` \[deg\] (see [`SyntheticLab`]).
    pub fn lab(&self, kind: SyntheticLab, phi: f64, repetition: u64) -> LabTarget {
        let (m1, m2) = self.mean(phi);
        let tests: Vec<DepositTest> = match kind {
            SyntheticLab::Exact => {
                let spread = [-2.0, -1.0, 0.0, 1.0, 2.0, 0.5, -0.5, 0.0];
                let test = |sign: f64| DepositTest {
                    alpha1_deg: spread.iter().map(|d| m1 + sign * 0.8 * d).collect(),
                    alpha2_deg: spread.iter().map(|d| m2 + sign * 0.5 * d).collect(),
                };
                vec![test(1.0), test(-1.0)]
            }
            SyntheticLab::Noisy {
                tests,
                direction_sd_deg: (d1, d2),
            } => {
                let mut rng = ChaCha8Rng::seed_from_u64(
                    repetition.wrapping_mul(0xD1B5_4A32_D192_ED03) ^ 0x1AB,
                );
                let mut normal = || -> f64 { StandardNormal.sample(&mut rng) };
                // A test's mean scatters as a simulated test's does: its level carries what
                // the eight directions' own scatter does not, and directions that would
                // scatter the mean more than that (M2's 4.8 deg against a test sd of 1.5) are
                // scaled down to all of it.
                let split = |sd: f64, dir: f64| {
                    let dir = dir.min(sd * 8f64.sqrt());
                    ((sd * sd - dir * dir / 8.0).max(0.0).sqrt(), dir)
                };
                let ((l1, d1), (l2, d2)) = (split(self.sd_deg.0, d1), split(self.sd_deg.1, d2));
                let rho = self.correlation;
                (0..tests)
                    .map(|_| {
                        let (z1, z2) = (normal(), normal());
                        let (c1, c2) = (
                            m1 + l1 * z1,
                            m2 + l2 * (rho * z1 + (1.0 - rho * rho).sqrt() * z2),
                        );
                        DepositTest {
                            alpha1_deg: (0..8).map(|_| c1 + d1 * normal()).collect(),
                            alpha2_deg: (0..8).map(|_| c2 + d2 * normal()).collect(),
                        }
                    })
                    .collect()
            }
        };
        LabTarget::from_tests(&tests).expect("a synthetic lab has tests")
    }
}

/// The lab a synthetic calibration is compared with.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum SyntheticLab {
    /// Two mirror-image tests whose means are the response at the truth exactly: the lab
    /// mean has no variance, and a study measures the simulations' share of the uncertainty
    /// alone (the study of BENCHMARKS.md A.5).
    Exact,
    /// `tests` tests drawn as the DEM's own are: a test's mean angles scatter about the
    /// response as a simulated test's do (`sd_deg`, `correlation`), and its eight directions
    /// about the test's level by `direction_sd_deg` \[deg\], so that the directions of one test
    /// are correlated through their shared level.
    Noisy {
        /// Lab tests drawn.
        tests: usize,
        /// Standard deviation of a direction's alpha1 and alpha2 about its test's level \[deg\].
        direction_sd_deg: (f64, f64),
    },
}

impl SyntheticLab {
    /// `tests` tests with M2's twin deposits' direction scatter (alpha1 4.0 and 5.6 deg,
    /// alpha2 0.29 and 0.31 deg over the eight directions of its two tests, BENCHMARKS.md
    /// 13.4): about 4.8 and 0.3 deg.
    pub fn m2_twin_like(tests: usize) -> Self {
        Self::Noisy {
            tests,
            direction_sd_deg: (4.8, 0.3),
        }
    }
}

/// The calibration's first design before the adaptive one: 5 evenly spaced angles, then 2 a
/// quarter spacing either side of the first estimate.
fn fixed_design_angles(first: &Calibration, range: [f64; 2]) -> Vec<f64> {
    let spacing = (range[1] - range[0]) / 4.0;
    let best = first.chosen().friction_deg;
    [-0.25, 0.25]
        .iter()
        .map(|k| round_friction((best + k * spacing).clamp(range[0], range[1])))
        .collect()
}

/// How often intervals covered the truth.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CoverageOutcome {
    /// Synthetic calibrations run.
    pub repetitions: usize,
    /// Repetitions whose calibration succeeded.
    pub calibrated: usize,
    /// Per objective (alpha1, alpha2, combined): intervals that held the truth.
    pub covered: [usize; 3],
    /// Median interval width per objective \[deg\].
    pub median_width_deg: [f64; 3],
    /// Runs of each repetition: the 5 + 2 angles times the replicates.
    pub runs_per_repetition: usize,
}

impl CoverageOutcome {
    /// Share of the calibrated repetitions whose interval of objective `k` (alpha1, alpha2,
    /// combined) held the truth [-].
    pub fn coverage(&self, k: usize) -> f64 {
        self.covered[k] as f64 / self.calibrated.max(1) as f64
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    crate::material::quantile(&v, 0.5)
}

/// How a study's design gives its runs seeds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum SeedLayout {
    /// A seed per run, as the service's calibrations run ([`step_runs`]).
    PerRun,
    /// Seeds 1..=replicates at every angle, as calibrations ran before BENCHMARKS.md 9.2 and
    /// sweeps still run: a seed's shared part ([`SyntheticResponse::seed_share`]) is then in
    /// every angle's runs.
    SharedAcrossAngles,
}

impl SeedLayout {
    fn runs(self, angles: &[f64], first_seed: u64, replicates: usize) -> Vec<(f64, u64)> {
        match self {
            Self::PerRun => step_runs(angles, first_seed, replicates),
            Self::SharedAcrossAngles => angles
                .iter()
                .flat_map(|&phi| (1..=replicates as u64).map(move |s| (phi, s)))
                .collect(),
        }
    }
}

/// Coverage of the intervals of the fixed 5 + 2 design with `replicates` seeds per angle laid
/// out by `layout`, over `repetitions` synthetic calibrations against a `lab` at `truth_deg`.
pub fn run_coverage(
    response: &SyntheticResponse,
    (lab_kind, truth_deg): (SyntheticLab, f64),
    (replicates, layout): (usize, SeedLayout),
    repetitions: usize,
    settings: &CalibrationSettings,
) -> CoverageOutcome {
    let range = settings.friction_range_deg;
    let first_angles = design_points(range, 5);
    let mut covered = [0; 3];
    let mut widths: [Vec<f64>; 3] = Default::default();
    let mut calibrated = 0;
    for rep in 0..repetitions as u64 {
        let lab = response.lab(lab_kind, truth_deg, rep);
        let first_runs = layout.runs(&first_angles, 1, replicates);
        let mut runs = response.runs(&first_runs, rep);
        let Ok(first) = calibrate(&runs, &lab, settings) else {
            continue;
        };
        let next_seed = first_runs.last().map_or(1, |&(_, s)| s + 1);
        let fixed = layout.runs(&fixed_design_angles(&first, range), next_seed, replicates);
        runs.extend(response.runs(&fixed, rep));
        let Ok(c) = calibrate(&runs, &lab, settings) else {
            continue;
        };
        calibrated += 1;
        for (k, &o) in Objective::ALL.iter().enumerate() {
            let e = c.estimates.of(o);
            if e.covers(truth_deg) {
                covered[k] += 1;
            }
            widths[k].extend(e.interval_width_deg());
        }
    }
    CoverageOutcome {
        repetitions,
        calibrated,
        covered,
        median_width_deg: widths.map(median),
        runs_per_repetition: 7 * replicates,
    }
}

/// What the adaptive design did over many synthetic calibrations.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AdaptiveOutcome {
    /// Synthetic calibrations run.
    pub repetitions: usize,
    /// Runs each repetition used.
    pub runs: Vec<usize>,
    /// Stops by the target width, the budget, out of reach, and limited by the lab.
    pub stopped_by_target: usize,
    /// Stops by the run budget.
    pub stopped_by_budget: usize,
    /// Stops because the lab's angles are out of the response's reach.
    pub stopped_unreachable: usize,
    /// Stops because the lab's tests, not the runs, limit the interval.
    pub stopped_lab_limited: usize,
    /// Final intervals of the chosen objective that held the truth.
    pub covered: usize,
    /// Median width of those final intervals \[deg\].
    pub median_width_deg: f64,
}

impl AdaptiveOutcome {
    /// Median runs of a repetition.
    pub fn median_runs(&self) -> f64 {
        median(self.runs.iter().map(|&r| r as f64).collect())
    }
}

/// The adaptive design, as the service runs it with the lab-limited stop at
/// `lab_limited_gain` ([`super::plan::LAB_LIMITED_GAIN`]; 0 never stops so), on `repetitions`
/// synthetic calibrations against a `lab` at `truth_deg`.
pub fn run_adaptive(
    response: &SyntheticResponse,
    (lab_kind, truth_deg): (SyntheticLab, f64),
    (design, lab_limited_gain): (&DesignSettings, f64),
    repetitions: usize,
    settings: &CalibrationSettings,
) -> AdaptiveOutcome {
    let mut out = AdaptiveOutcome {
        repetitions,
        runs: Vec::new(),
        stopped_by_target: 0,
        stopped_by_budget: 0,
        stopped_unreachable: 0,
        stopped_lab_limited: 0,
        covered: 0,
        median_width_deg: f64::NAN,
    };
    let mut widths = Vec::new();
    for rep in 0..repetitions as u64 {
        let lab = response.lab(lab_kind, truth_deg, rep);
        let simulate = |planned: &[(f64, u64)]| response.runs(planned, rep);
        let Ok(d) = run_design(&lab, (design, lab_limited_gain), settings, simulate) else {
            continue;
        };
        match d.stop {
            StopReason::TargetWidth => out.stopped_by_target += 1,
            StopReason::Budget => out.stopped_by_budget += 1,
            StopReason::Unreachable => out.stopped_unreachable += 1,
            StopReason::LabLimited => out.stopped_lab_limited += 1,
        }
        let e = d.calibration.chosen();
        if e.covers(truth_deg) {
            out.covered += 1;
        }
        widths.extend(e.interval_width_deg());
        out.runs.push(d.runs.len());
    }
    out.median_width_deg = median(widths);
    out
}

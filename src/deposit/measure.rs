//! Deposit angles from the final sphere positions, as the lab reads them off photographs.
//!
//! For each of 8 directions theta_k = theta_0 + 45 k degrees (theta_0 = 0 unless an offset is
//! set, to sample how much the choice of the lab's 8 directions alone moves a mean angle) a
//! profile h(s) of the deposit is built:
//! - `Silhouette` (default): what a camera looking horizontally along theta_k sees: over each
//!   lateral position s (bins of a quarter grain), the highest sphere surface over the whole
//!   depth and over the bin's width. The flank measured is the one at s > 0 (azimuth theta_k + 90 deg).
//! - `Sector`: the top of the sphere surfaces whose centres lie within +-22.5 deg of azimuth
//!   theta_k, against the radial distance s.
//!
//! H is the highest point of the profile; its foot the outer edge of the last occupied bin
//! reached from the peak without crossing an empty bin (isolated grains beyond a gap do not
//! count). alpha2 = atan(H / R), R the deposit's radius (the paper's right triangle): the
//! plate's radius where the deposit covers the plate, the foot where it does not (see
//! [`RIM_TOLERANCE_GRAINS`]); the foot of a covered plate lies beyond the rim by the grains
//! overhanging it, which would read alpha2 low. alpha1 is the steepest least-squares line
//! through the profile over a window of `window_grains` grain diameters, slid along the flank
//! from the peak to the foot.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// How the profile of a direction is built.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum ProfileMode {
    /// What a camera looking along the direction sees: the highest surface over each lateral
    /// position.
    Silhouette,
    /// The top surfaces of the spheres within +-22.5 deg of the direction's azimuth, against
    /// the radial distance.
    Sector,
}

/// Settings of the measurement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MeasureConfig {
    /// Grain diameter the window and bins are expressed in (the material's d50) \[m\].
    pub grain_diameter_m: f64,
    /// Width of the alpha1 fitting window, in grain diameters.
    pub window_grains: f64,
    /// Width of a profile bin, in grain diameters.
    pub bin_grains: f64,
    /// Silhouette (the lab's photographs) or sector profiles.
    pub mode: ProfileMode,
    /// Azimuth of the first of the 8 directions \[deg\].
    pub direction_offset_deg: f64,
    /// Radius of the plate the deposit stands on, centred on the deposit's centre \[m\]; None
    /// when there is none to know (every direction's radius is then its foot).
    pub plate_radius_m: Option<f64>,
}

/// A direction's deposit covers the plate when its foot reaches within this many grain
/// diameters (d50) of the rim [-]. A grain in a narrower strip along the rim would have its
/// centre of mass about over the rim, and fall off: a foot that close is material that ran
/// to the rim, not a deposit stopping short of it. Half a grain also exceeds the profile's
/// bin (a quarter grain) and, in `Sector` mode (sphere centres, not surfaces), the radius of
/// the outer spheres of a grain at the rim.
pub const RIM_TOLERANCE_GRAINS: f64 = 0.5;

/// Default alpha1 window: 4 grain diameters. The flank of a 8 kg deposit of M2 spans about
/// 8 d50 from the peak to the toe; half of it is the longest window that stays within the
/// steep upper part the lab's steepest line follows, while a shorter one (2.5 d50) reads the
/// roughness of single grains (BENCHMARKS.md shows the sensitivity).
pub const DEFAULT_WINDOW_GRAINS: f64 = 4.0;

impl MeasureConfig {
    /// The default settings for grains of diameter `grain_diameter_m`.
    pub fn new(grain_diameter_m: f64) -> Self {
        Self {
            grain_diameter_m,
            window_grains: DEFAULT_WINDOW_GRAINS,
            bin_grains: 0.25,
            mode: ProfileMode::Silhouette,
            direction_offset_deg: 0.0,
            plate_radius_m: None,
        }
    }
}

/// The profile of one direction: bin centres s \[m\] and heights h \[m\] (NaN-free: empty bins
/// are absent).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    /// The direction's azimuth \[deg\].
    pub direction_deg: f64,
    /// Bin centres: lateral (silhouette) or radial (sector) position \[m\].
    pub s_m: Vec<f64>,
    /// Height of the profile in each bin \[m\].
    pub h_m: Vec<f64>,
}

/// Which radius alpha2 of a direction uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RadiusSource {
    /// The plate's: the deposit covers it.
    Plate,
    /// The profile's foot: no plate is known, or the deposit stops short of its rim.
    Silhouette,
}

/// The angles of one direction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DirectionAngles {
    /// The direction's azimuth \[deg\].
    pub direction_deg: f64,
    /// The steepest least-squares slope of the flank over the window \[deg\].
    pub alpha1_deg: f64,
    /// atan(height / radius).
    pub alpha2_deg: f64,
    /// The profile's highest point above the base \[m\].
    pub height_m: f64,
    /// The deposit's radius alpha2 uses \[m\].
    pub radius_m: f64,
    /// The profile's foot \[m\]: the silhouette's (in `Sector` mode the sector profile's).
    pub silhouette_radius_m: f64,
    /// Whether `radius_m` is the plate's or the profile's foot.
    pub radius_source: RadiusSource,
    /// The least-squares line alpha1 is the slope of, over the steepest window (the whole
    /// flank when it is shorter than the window), for drawing what was measured.
    pub alpha1_line: FitLine,
}

/// A fitted line over a stretch of a profile: its ends at lateral positions `s_m` \[m\], with
/// the line's heights there `h_m` \[m\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FitLine {
    /// Lateral positions of the line's ends \[m\].
    pub s_m: [f64; 2],
    /// The line's heights there \[m\].
    pub h_m: [f64; 2],
}

impl FitLine {
    /// The least-squares line of h against s over these points, and its slope dh/ds [-]
    /// (as fitted, not from the rounded ends).
    fn fit(s: &[f64], h: &[f64]) -> (Self, f64) {
        let (slope, intercept) = fit_line(s, h);
        let ends = [s[0], s[s.len() - 1]];
        let line = Self {
            s_m: ends,
            h_m: ends.map(|x| intercept + slope * x),
        };
        (line, slope)
    }
}

/// Profiles and angles of the 8 directions, for spheres (centre, radius) \[m\] of a deposit
/// centred on `centre` (x, y) \[m\] with its base at z = `base_z` \[m\]. None for a direction
/// where no flank can be measured (fewer than two occupied bins beyond the peak).
pub fn measure(
    spheres: &[(Vector3<f64>, f64)],
    centre: (f64, f64),
    base_z: f64,
    config: &MeasureConfig,
) -> Vec<(Profile, Option<DirectionAngles>)> {
    (0..8)
        .map(|k| {
            let direction_deg = config.direction_offset_deg + 45.0 * k as f64;
            let profile = build_profile(spheres, centre, base_z, direction_deg, config);
            let angles = angles(&profile, config);
            (profile, angles)
        })
        .collect()
}

fn build_profile(
    spheres: &[(Vector3<f64>, f64)],
    centre: (f64, f64),
    base_z: f64,
    direction_deg: f64,
    config: &MeasureConfig,
) -> Profile {
    let theta = direction_deg.to_radians();
    let bin = config.bin_grains * config.grain_diameter_m;
    let (sin, cos) = theta.sin_cos();
    let reach = spheres
        .iter()
        .map(|(c, r)| ((c.x - centre.0).powi(2) + (c.y - centre.1).powi(2)).sqrt() + r)
        .fold(0.0, f64::max);
    let n = (reach / bin).ceil() as usize + 1;
    let mut top = vec![f64::NEG_INFINITY; n];
    for (c, r) in spheres {
        let (dx, dy) = (c.x - centre.0, c.y - centre.1);
        let z = c.z - base_z;
        match config.mode {
            ProfileMode::Silhouette => {
                // Lateral axis l = (-sin, cos): s = l . (c - centre).
                let s = -sin * dx + cos * dy;
                let first = ((s - r) / bin).floor().max(0.0) as usize;
                let last = (((s + r) / bin).floor().max(-1.0) + 1.0) as usize;
                for (k, t) in top.iter_mut().enumerate().take(last.min(n)).skip(first) {
                    // The sphere's highest point within the bin [k bin, (k + 1) bin].
                    let (a, b) = (k as f64 * bin, (k + 1) as f64 * bin);
                    let u = if s < a {
                        a - s
                    } else if s > b {
                        s - b
                    } else {
                        0.0
                    };
                    if u < *r {
                        *t = t.max(z + (r * r - u * u).sqrt());
                    }
                }
            }
            ProfileMode::Sector => {
                let azimuth = dy.atan2(dx);
                let off = (azimuth - theta + std::f64::consts::PI)
                    .rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
                if off.abs() <= std::f64::consts::FRAC_PI_8 {
                    let rho = (dx * dx + dy * dy).sqrt();
                    let k = (rho / bin) as usize;
                    if k < n {
                        top[k] = top[k].max(z + r);
                    }
                }
            }
        }
    }
    let (mut s_m, mut h_m) = (Vec::new(), Vec::new());
    for (k, &t) in top.iter().enumerate() {
        if t.is_finite() {
            s_m.push((k as f64 + 0.5) * bin);
            h_m.push(t.max(0.0));
        }
    }
    Profile {
        direction_deg,
        s_m,
        h_m,
    }
}

fn angles(p: &Profile, config: &MeasureConfig) -> Option<DirectionAngles> {
    let bin = config.bin_grains * config.grain_diameter_m;
    let peak = (0..p.h_m.len()).max_by(|&a, &b| p.h_m[a].total_cmp(&p.h_m[b]))?;
    // Walk outwards from the peak while bins stay contiguous.
    let mut edge = peak;
    while edge + 1 < p.s_m.len() && p.s_m[edge + 1] - p.s_m[edge] < 1.5 * bin {
        edge += 1;
    }
    if edge < peak + 2 {
        return None;
    }
    let height = p.h_m[peak];
    let foot = p.s_m[edge] + 0.5 * bin;
    let (radius, radius_source) = match config.plate_radius_m {
        Some(plate) if foot >= plate - RIM_TOLERANCE_GRAINS * config.grain_diameter_m => {
            (plate, RadiusSource::Plate)
        }
        _ => (foot, RadiusSource::Silhouette),
    };
    let window = config.window_grains * config.grain_diameter_m;
    let mut steepest: Option<(FitLine, f64)> = None;
    for start in peak..edge {
        let end = (start..=edge)
            // Half a bin of slack: bin centres sit exactly a window apart, and rounding must
            // not decide whether the last one is in.
            .take_while(|&k| p.s_m[k] - p.s_m[start] <= window + 0.5 * bin)
            .last()
            .unwrap_or(start);
        // The same half bin of slack: spans are whole bins, and at the default window (16
        // bins) three quarters is exactly 12, so without it the last bit of d50 decided
        // whether a 12-bin window counts (up to 2.3 deg on a full-size direction).
        if p.s_m[end] - p.s_m[start] + 0.5 * bin < 0.75 * window || end < start + 2 {
            continue;
        }
        let fit = FitLine::fit(&p.s_m[start..=end], &p.h_m[start..=end]);
        if steepest.is_none_or(|(_, slope)| -fit.1 > -slope) {
            steepest = Some(fit);
        }
    }
    // The flank is shorter than the window: fit the whole flank.
    let (line, slope) =
        steepest.unwrap_or_else(|| FitLine::fit(&p.s_m[peak..=edge], &p.h_m[peak..=edge]));
    Some(DirectionAngles {
        direction_deg: p.direction_deg,
        alpha1_deg: (-slope).atan().to_degrees(),
        alpha2_deg: (height / radius).atan().to_degrees(),
        height_m: height,
        radius_m: radius,
        silhouette_radius_m: foot,
        radius_source,
        alpha1_line: line,
    })
}

/// Means of alpha1 and alpha2 \[deg\] over `sets` sets of the 8 directions, each set turned by
/// 45/`sets` deg from the last (4 sets: 32 directions 11.25 deg apart), or None unless every
/// direction has a flank. Their expected values over seeds are those of the 8 directions'
/// means, without most of the noise of which 8 directions a test happens to look along
/// (BENCHMARKS.md 8.5): a comparison of two settings needs fewer tests with them.
pub fn dense_mean_angles(
    spheres: &[(Vector3<f64>, f64)],
    centre: (f64, f64),
    base_z: f64,
    config: &MeasureConfig,
    sets: usize,
) -> (Option<f64>, Option<f64>) {
    let angles: Vec<Option<DirectionAngles>> = (0..sets)
        .flat_map(|k| {
            let turned = MeasureConfig {
                direction_offset_deg: config.direction_offset_deg + 45.0 * k as f64 / sets as f64,
                ..*config
            };
            measure(spheres, centre, base_z, &turned)
                .into_iter()
                .map(|(_, a)| a)
        })
        .collect();
    mean_angles(&angles)
}

/// Means of alpha1 and alpha2 \[deg\] over directions, each None unless every direction has a
/// flank.
pub fn mean_angles(angles: &[Option<DirectionAngles>]) -> (Option<f64>, Option<f64>) {
    let mean = |pick: fn(&DirectionAngles) -> f64| {
        mean_angle(
            &angles
                .iter()
                .map(|a| a.as_ref().map(pick))
                .collect::<Vec<_>>(),
        )
    };
    (mean(|a| a.alpha1_deg), mean(|a| a.alpha2_deg))
}

/// Mean of per-direction angles \[deg\], or None unless every direction has one.
pub fn mean_angle(angles: &[Option<f64>]) -> Option<f64> {
    let known: Vec<f64> = angles.iter().flatten().copied().collect();
    (!known.is_empty() && known.len() == angles.len())
        .then(|| known.iter().sum::<f64>() / known.len() as f64)
}

/// Least-squares slope and intercept of h against s.
fn fit_line(s: &[f64], h: &[f64]) -> (f64, f64) {
    let n = s.len() as f64;
    let ms = s.iter().sum::<f64>() / n;
    let mh = h.iter().sum::<f64>() / n;
    let sxy: f64 = s.iter().zip(h).map(|(a, b)| (a - ms) * (b - mh)).sum();
    let sxx: f64 = s.iter().map(|a| (a - ms) * (a - ms)).sum();
    let slope = sxy / sxx;
    (slope, mh - slope * ms)
}

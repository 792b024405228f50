//! Random irregularity profiles: a sum of harmonics drawn from a one-sided spectrum with a
//! seed, tabulated once per run (docs/vehicles.md).

use std::fmt::Debug;

use serde::{Deserialize, Serialize};

use crate::error::{Issue, KeyPath, require_positive};
use crate::register_plugin;

use super::Irregularity;
use crate::vehicle::kinds;

/// Spectra of vertical track irregularity (one-sided, in m² per rad/m, Ω in rad/m).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Spectrum {
    /// German high-speed track, low interference: A_v = 4.032e-7 m² rad/m.
    GermanLow,
    /// German high-speed track, high interference: A_v = 1.080e-6 m² rad/m.
    GermanHigh,
    /// US FRA class 1 (worst) … 6 (best).
    Fra1,
    /// FRA class 2.
    Fra2,
    /// FRA class 3.
    Fra3,
    /// FRA class 4.
    Fra4,
    /// FRA class 5.
    Fra5,
    /// FRA class 6.
    Fra6,
    /// Chinese high-speed ballastless track (TB/T 3352-2014).
    Chinese,
}

impl Spectrum {
    /// One-sided PSD S(Ω), m²/(rad/m), at Ω (rad/m).
    pub fn density(self, omega: f64) -> f64 {
        let w2 = omega * omega;
        let german = |av: f64| {
            let (wc, wr) = (0.8246f64, 0.0206f64);
            av * wc * wc / ((w2 + wr * wr) * (w2 + wc * wc))
        };
        let fra = |av_cm: f64| {
            let (k, wc) = (0.25, 0.8245f64);
            1e-4 * k * av_cm * wc * wc / (w2 * (w2 + wc * wc))
        };
        match self {
            Spectrum::GermanLow => german(4.032e-7),
            Spectrum::GermanHigh => german(1.080e-6),
            Spectrum::Fra1 => fra(1.2107),
            Spectrum::Fra2 => fra(1.0181),
            Spectrum::Fra3 => fra(0.6816),
            Spectrum::Fra4 => fra(0.5376),
            Spectrum::Fra5 => fra(0.2095),
            Spectrum::Fra6 => fra(0.0339),
            Spectrum::Chinese => {
                // S(n) = A / n^k mm²/(1/m) with n = Ω/2π; S(Ω) = S(n)/2π in m²/(rad/m).
                let n = omega / (2.0 * std::f64::consts::PI);
                let (a, k) = if n < 0.0187 {
                    (1.0544e-5, 3.3891)
                } else if n < 0.0474 {
                    (3.5588e-3, 1.9271)
                } else if n < 0.1533 {
                    (1.9784e-2, 1.3643)
                } else {
                    (3.9488e-4, 3.4516)
                };
                1e-6 * a / n.powf(k) / (2.0 * std::f64::consts::PI)
            }
        }
    }
}

/// A random profile with a given one-sided PSD, as a sum of `harmonics` cosines with
/// equally spaced wavenumbers Ωᵢ (bin centres) and random phases:
/// `r(x) = Σ √(2 Sᵢ) cos(Ωᵢ x + φᵢ)` with `Sᵢ = ∫_bin S dΩ` (Simpson inside each bin, since the
/// spectra fall steeply), so that σ² = Σ Sᵢ = ∫ S dΩ over the band. Equal spacing keeps the
/// harmonics orthogonal over any window longer than 2π/ΔΩ, so a sample's σ matches.
/// The profile is tabulated once on `[from, to]` at `step` and interpolated linearly.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RandomProfile {
    /// Spectrum.
    pub spectrum: Spectrum,
    /// Random seed (same seed, same profile).
    #[serde(default)]
    pub seed: u64,
    /// Shortest wavelength, m (default 1).
    #[serde(default = "default_lmin")]
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub wavelength_min: f64,
    /// Longest wavelength, m (default 80).
    #[serde(default = "default_lmax")]
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub wavelength_max: f64,
    /// Number of harmonics (default 2000).
    #[serde(default = "default_harmonics")]
    #[schemars(extend("minimum" = 1))]
    pub harmonics: usize,
    /// Start of the tabulated range, m (default −100).
    #[serde(default = "default_from")]
    pub from: f64,
    /// End of the tabulated range, m (default 2000); outside it the profile is 0.
    #[serde(default = "default_to")]
    pub to: f64,
    /// Table step, m (default 0.05).
    #[serde(default = "default_step")]
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub step: f64,
    #[serde(skip)]
    #[schemars(skip)]
    table: std::sync::OnceLock<Vec<f64>>,
    /// `(r′, r″)` at the table's points, built only when asked for (permanent contact).
    #[serde(skip)]
    #[schemars(skip)]
    derivatives: std::sync::OnceLock<Vec<[f64; 2]>>,
}

fn default_lmin() -> f64 {
    1.0
}
fn default_lmax() -> f64 {
    80.0
}
fn default_harmonics() -> usize {
    2000
}
fn default_from() -> f64 {
    -100.0
}
fn default_to() -> f64 {
    2000.0
}
fn default_step() -> f64 {
    0.05
}

impl RandomProfile {
    /// A profile with the default band, range and table.
    pub fn new(spectrum: Spectrum, seed: u64) -> Self {
        Self {
            spectrum,
            seed,
            wavelength_min: default_lmin(),
            wavelength_max: default_lmax(),
            harmonics: default_harmonics(),
            from: default_from(),
            to: default_to(),
            step: default_step(),
            table: std::sync::OnceLock::new(),
            derivatives: std::sync::OnceLock::new(),
        }
    }

    /// `(Ωᵢ, amplitude, phase)` of every harmonic (deterministic for a seed: SplitMix64).
    pub fn components(&self) -> Vec<(f64, f64, f64)> {
        let (w0, w1) = (
            2.0 * std::f64::consts::PI / self.wavelength_max,
            2.0 * std::f64::consts::PI / self.wavelength_min,
        );
        let n = self.harmonics.max(1);
        let dw = (w1 - w0) / n as f64;
        let bin = |a: f64| {
            // Composite Simpson with 8 intervals over [a, a + ΔΩ].
            let h = dw / 8.0;
            (0..=8)
                .map(|k| {
                    let c = if k == 0 || k == 8 {
                        1.0
                    } else if k % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    };
                    c * self.spectrum.density(a + k as f64 * h)
                })
                .sum::<f64>()
                * h
                / 3.0
        };
        // SplitMix64 started one increment past the seed (the phases of every profile
        // written so far depend on it).
        use rand_xoshiro::rand_core::{Rng as _, SeedableRng};
        let mut rng = rand_xoshiro::SplitMix64::seed_from_u64(self.seed.wrapping_add(0x9E37_79B9_7F4A_7C15));
        let mut next = || rng.next_u64() as f64 / u64::MAX as f64;
        (0..n)
            .map(|i| {
                let a = w0 + i as f64 * dw;
                (a + 0.5 * dw, (2.0 * bin(a)).sqrt(), 2.0 * std::f64::consts::PI * next())
            })
            .collect()
    }

    /// Variance of the profile, σ² = Σ Sᵢ, m².
    pub fn variance(&self) -> f64 {
        self.components().iter().map(|c| 0.5 * c.1 * c.1).sum()
    }

    fn table(&self) -> &[f64] {
        self.table.get_or_init(|| {
            let m = ((self.to - self.from) / self.step).ceil().max(1.0) as usize + 1;
            let mut t = vec![0.0; m];
            // Each harmonic by rotation: cos(Ω(x+h)+φ) from cos and sin at x, no trig per
            // point. The rotation is a chain (each point waits on the last), so harmonics go
            // through it [`LANES`] at a time, side by side: the lanes' chains overlap and
            // vectorise (4× faster than one harmonic at a time; this table is built for every
            // passage of a study).
            const LANES: usize = 4;
            let components = self.components();
            for group in components.chunks(LANES) {
                let (mut amp, mut rot_s, mut rot_c, mut cx, mut sx) =
                    ([0.0; LANES], [0.0; LANES], [1.0; LANES], [0.0; LANES], [0.0; LANES]);
                for (l, &(w, a, phi)) in group.iter().enumerate() {
                    amp[l] = a;
                    (rot_s[l], rot_c[l]) = (w * self.step).sin_cos();
                    (sx[l], cx[l]) = (w * self.from + phi).sin_cos();
                }
                for v in t.iter_mut() {
                    let mut sum = [0.0; LANES];
                    for l in 0..LANES {
                        sum[l] = amp[l] * cx[l];
                        (cx[l], sx[l]) =
                            (cx[l] * rot_c[l] - sx[l] * rot_s[l], sx[l] * rot_c[l] + cx[l] * rot_s[l]);
                    }
                    *v += (sum[0] + sum[1]) + (sum[2] + sum[3]);
                }
            }
            t
        })
    }
}

impl RandomProfile {
    /// `(r′, r″)` at the table's points, the sums of the harmonics' derivatives
    /// (`−aΩ sin`, `−aΩ² cos`) by the same rotation as the table.
    fn derivative_table(&self) -> &[[f64; 2]] {
        self.derivatives.get_or_init(|| {
            let m = self.table().len();
            let mut t = vec![[0.0; 2]; m];
            for &(w, a, phi) in &self.components() {
                let (rot_s, rot_c) = (w * self.step).sin_cos();
                let (mut sx, mut cx) = (w * self.from + phi).sin_cos();
                for d in t.iter_mut() {
                    d[0] -= a * w * sx;
                    d[1] -= a * w * w * cx;
                    (cx, sx) = (cx * rot_c - sx * rot_s, sx * rot_c + cx * rot_s);
                }
            }
            t
        })
    }

    /// Linear interpolation of the derivative table's column `k` at x (0 outside the range).
    fn derivative(&self, x: f64, k: usize) -> f64 {
        if !(x >= self.from && x <= self.to) {
            return 0.0;
        }
        let t = self.derivative_table();
        let p = (x - self.from) / self.step;
        let i = (p.floor() as usize).min(t.len().saturating_sub(2));
        let f = p - i as f64;
        t[i][k] * (1.0 - f) + t.get(i + 1).map_or(t[i][k], |d| d[k]) * f
    }
}

impl PartialEq for RandomProfile {
    fn eq(&self, o: &Self) -> bool {
        (self.spectrum, self.seed, self.harmonics) == (o.spectrum, o.seed, o.harmonics)
            && [self.wavelength_min, self.wavelength_max, self.from, self.to, self.step]
                == [o.wavelength_min, o.wavelength_max, o.from, o.to, o.step]
    }
}

#[typetag::serde(name = "random")]
impl Irregularity for RandomProfile {
    fn seed(&self) -> Option<u64> {
        Some(self.seed)
    }
    fn with_seed(&self, seed: u64) -> Option<Box<dyn Irregularity>> {
        // A fresh table: the clone would carry the one drawn with the old seed.
        Some(Box::new(RandomProfile {
            seed,
            table: std::sync::OnceLock::new(),
            derivatives: std::sync::OnceLock::new(),
            ..self.clone()
        }))
    }
    fn elevation(&self, x: f64) -> f64 {
        if !(x >= self.from && x <= self.to) {
            return 0.0;
        }
        let t = self.table();
        let p = (x - self.from) / self.step;
        let i = (p.floor() as usize).min(t.len().saturating_sub(2));
        let f = p - i as f64;
        t[i] * (1.0 - f) + t.get(i + 1).copied().unwrap_or(t[i]) * f
    }
    /// The harmonics' own slope, tabulated like the elevation.
    fn slope(&self, x: f64) -> f64 {
        self.derivative(x, 0)
    }
    /// The harmonics' own curvature, tabulated like the elevation.
    fn curvature(&self, x: f64) -> f64 {
        self.derivative(x, 1)
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        require_positive(&mut v, path.key("wavelength_min"), self.wavelength_min, "shortest wavelength (m)");
        if self.wavelength_max.partial_cmp(&self.wavelength_min) != Some(std::cmp::Ordering::Greater) {
            v.push(Issue::new(path.key("wavelength_max"), "must exceed wavelength_min"));
        }
        if self.to.partial_cmp(&self.from) != Some(std::cmp::Ordering::Greater) {
            v.push(Issue::new(path.key("to"), "must exceed `from`"));
        }
        require_positive(&mut v, path.key("step"), self.step, "table step (m)");
        if self.step > 0.25 * self.wavelength_min {
            v.push(Issue::new(
                path.key("step"),
                "the table step must be ≤ a quarter of the shortest wavelength",
            ));
        }
        // Sizes bounded before the table is built: points × harmonics is the work, points the
        // memory (8 bytes each).
        if !(self.from.is_finite() && self.to.is_finite()) {
            v.push(Issue::new(path.key("to"), "`from` and `to` must be finite (m)"));
        } else if self.step > 0.0 {
            let points = (self.to - self.from) / self.step;
            if points > MAX_TABLE_POINTS {
                v.push(Issue::new(
                    path.key("to"),
                    format!(
                        "[{:e}, {:e}] m at a step of {:e} m is a table of {points:.3e} points ({:.1e} GiB); at most {MAX_TABLE_POINTS:e}: \
                         narrow the range to the track or enlarge `step`",
                        self.from,
                        self.to,
                        self.step,
                        points * 8.0 / (1u64 << 30) as f64
                    ),
                ));
            } else if points * self.harmonics as f64 > MAX_TABLE_WORK {
                v.push(Issue::new(
                    path.key("harmonics"),
                    format!(
                        "{} harmonics over {points:.3e} table points is {:.3e} operations (at most {MAX_TABLE_WORK:e}, \
                         seconds): fewer harmonics or a shorter range",
                        self.harmonics,
                        points * self.harmonics as f64
                    ),
                ));
            }
        }
        v
    }
}

/// Most points of a random profile's table (80 MB).
const MAX_TABLE_POINTS: f64 = 1e7;

/// Most operations (points × harmonics) to build a random profile's table: about ten seconds.
const MAX_TABLE_WORK: f64 = 1e10;

register_plugin! {
    kind: kinds::IRREGULARITY,
    name: "random",
    ty: RandomProfile,
    summary: "random profile from a PSD (german-low/high, fra-1…6, chinese) with a seed and a wavelength band",
    example: r#"{ type = "random", spectrum = "german-low", seed = 1 }"#,
}

//! Seeded gyro records with the five IEEE Std 952 noise terms, for tests, demos and recovery
//! studies. Rate samples `y_k` at `rate` Hz (τ₀ = 1/rate), in the user's rate unit u, with the
//! coefficients of [`GyroNoise`] in the units of the noise-model fit (Q in u·s, N in u·√s, B in u,
//! K in u/√s, R in u/s), so that the Allan variance is
//! `σ²(τ) = 3Q²/τ² + N²/τ + (2 ln2/π) B² + K²τ/3 + R²τ²/2` (τ ≫ τ₀):
//!
//! - angle random walk: white rate noise of variance `N²/τ₀`;
//! - rate random walk: `b_{k+1} = b_k + K √τ₀ w_k`;
//! - quantization: the angle carries independent uniform errors `q_k` of standard deviation Q
//!   (a quantizer of step `Q√12`), so the rate gains `(q_{k+1} - q_k)/τ₀`;
//! - bias instability: flicker rate noise of one-sided PSD `B²/(π f)`, made as a sum of
//!   first-order Gauss–Markov processes with corner frequencies three per decade (ratio
//!   r = 10^⅓) from `0.3/τ₀` down to `0.01/(n τ₀)`. Each has the same variance `B² ln r / π`:
//!   Lorentzians `4σ²T/(1 + (2πfT)²)` summed over log-spaced corners with that weight integrate
//!   to `B²/(π f)` (∫ du/(1+u²) = π/2). The exact Allan variance of this sum is the flat
//!   `(2 ln2/π) B²` within −1.4 % … +2.1 % from τ = 2τ₀ to a quarter of the record (+16 % at
//!   τ₀, where no sampled flicker noise is flat; the top corner was chosen for that). Unlike an
//!   FFT (Kasdin) generator it streams, needs no memory beyond the output, and gives the same
//!   bits natively and in wasm;
//! - rate ramp: `R t_k`, `t_k = k τ₀`.

use serde::Deserialize;

use crate::allan::terms::{Term, Terms};
use crate::error::{Error, Result};
use crate::random::Rng;

/// The five coefficients (zero: the term is absent), in the units of the module notes.
pub type GyroNoise = Terms<f64>;

/// What [`simulate_gyro`] is asked, as the JS API writes it: `{ rate, n, seed, quantization?,
/// angleRandomWalk?, biasInstability?, rateRandomWalk?, rateRamp? }` (absent terms are zero).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulateOptions {
    /// Sample rate, Hz.
    pub rate: f64,
    /// Number of samples.
    pub n: usize,
    /// Seed of the generator.
    pub seed: u64,
    /// The noise.
    pub noise: GyroNoise,
}

impl<'de> serde::Deserialize<'de> for SimulateOptions {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        d.deserialize_map(SimulateVisitor)
    }
}

/// Reads the three settings and the terms, by the terms' own names.
struct SimulateVisitor;

impl<'de> serde::de::Visitor<'de> for SimulateVisitor {
    type Value = SimulateOptions;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("{ rate, n, seed } and the noise terms")
    }

    fn visit_map<A: serde::de::MapAccess<'de>>(
        self,
        mut map: A,
    ) -> std::result::Result<SimulateOptions, A::Error> {
        use serde::de::{Error as _, IntoDeserializer};
        const KEYS: [&str; 8] = [
            "rate",
            "n",
            "seed",
            "quantization",
            "angleRandomWalk",
            "biasInstability",
            "rateRandomWalk",
            "rateRamp",
        ];
        let (mut rate, mut n, mut seed) = (None, None, None);
        let mut noise = GyroNoise::default();
        while let Some(key) = map.next_key::<String>()? {
            match key.as_str() {
                "rate" => rate = Some(map.next_value()?),
                "n" => n = Some(map.next_value()?),
                "seed" => seed = Some(map.next_value()?),
                name => {
                    let term = Term::deserialize(name.into_deserializer()).map_err(
                        |_: serde::de::value::Error| A::Error::unknown_field(name, &KEYS),
                    )?;
                    noise[term] = map.next_value()?;
                }
            }
        }
        Ok(SimulateOptions {
            rate: rate.ok_or_else(|| A::Error::missing_field("rate"))?,
            n: n.ok_or_else(|| A::Error::missing_field("n"))?,
            seed: seed.ok_or_else(|| A::Error::missing_field("seed"))?,
            noise,
        })
    }
}

/// The longest record simulated.
pub const MAX_SAMPLES: usize = 1_000_000_000;

/// Corner frequencies per decade of the flicker generator.
const POLES_PER_DECADE: f64 = 3.0;

/// `n` rate samples at `rate` Hz with the noise `noise`, seeded.
///
/// ```
/// use gyrokit::allan::simulate::{simulate_gyro, GyroNoise};
/// let noise = GyroNoise { angle_random_walk: 0.01, ..GyroNoise::default() };
/// let y = simulate_gyro(100.0, 1000, 7, &noise)?;
/// assert_eq!(y, simulate_gyro(100.0, 1000, 7, &noise)?);
/// # Ok::<(), gyrokit::Error>(())
/// ```
///
/// # Errors
/// [`Error::InvalidOption`] for a rate that is not positive, n = 0 or above [`MAX_SAMPLES`], or a
/// coefficient that is negative or not finite; [`Error::InvalidInput`] when the memory for n
/// samples is not there (naming the size: 1e9 samples are 8 GB, beyond a wasm instance's 4 GB)
/// or the record overflows f64.
pub fn simulate_gyro(rate: f64, n: usize, seed: u64, noise: &GyroNoise) -> Result<Vec<f64>> {
    if !(rate > 0.0 && rate.is_finite()) {
        return Err(Error::InvalidOption {
            name: "rate".into(),
            message: format!("the sample rate must be positive (Hz), found {rate}"),
        });
    }
    if !(1..=MAX_SAMPLES).contains(&n) {
        return Err(Error::InvalidOption {
            name: "n".into(),
            message: format!("expected a whole number of samples from 1 to 1e9, found {n}"),
        });
    }
    for (term, &value) in noise.iter() {
        if !(value >= 0.0 && value.is_finite()) {
            return Err(Error::InvalidOption {
                name: term.field().into(),
                message: format!("a noise coefficient must be finite and ≥ 0, found {value}"),
            });
        }
    }
    let tau0 = 1.0 / rate;
    let mut rng = Rng::new(seed);
    let mut y = crate::series::try_filled(n, 0.0, WHAT, "the simulated record")
        // The size is the caller's `n`: say so (the report's #584, #585, #741 read only a count).
        .map_err(|e| Error::InvalidInput {
            what: WHAT,
            message: format!("{}; take a smaller `n`", e.detail()),
        })?;

    if noise.angle_random_walk > 0.0 {
        let sigma = noise.angle_random_walk / tau0.sqrt();
        y.iter_mut().for_each(|v| *v += sigma * rng.normal());
    }
    if noise.rate_random_walk > 0.0 {
        let step = noise.rate_random_walk * tau0.sqrt();
        let mut b = 0.0;
        for v in y.iter_mut() {
            *v += b;
            b += step * rng.normal();
        }
    }
    if noise.quantization > 0.0 {
        let half_width = noise.quantization * 3f64.sqrt(); // uniform on ±Q√3: std Q
        let mut previous = half_width * (2.0 * rng.uniform() - 1.0);
        for v in y.iter_mut() {
            let next = half_width * (2.0 * rng.uniform() - 1.0);
            *v += (next - previous) / tau0;
            previous = next;
        }
    }
    if noise.bias_instability > 0.0 {
        add_flicker(&mut y, tau0, noise.bias_instability, &mut rng);
    }
    if noise.rate_ramp > 0.0 {
        for (k, v) in y.iter_mut().enumerate() {
            *v += noise.rate_ramp * k as f64 * tau0;
        }
    }
    if let Some((i, v)) = y.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(Error::InvalidInput {
            what: WHAT,
            message: format!(
                "values too large for the simulated record: sample {i} is {v} \
                 (the values must stay below 1.8e308)"
            ),
        });
    }
    Ok(y)
}

/// The exact Allan variance, at averaging factor `m`, of the records [`simulate_gyro`] makes
/// with `rate`, `n` and `noise` (the expectation over seeds; the oadev's too): the truth a
/// coverage study checks intervals against. Unlike the module notes' `σ²(τ)` it is exact at
/// every m: white `N²/τ`, quantization `3Q²/τ²`, random walk `K²τ₀ (2m² + 1)/(6m)`, ramp
/// `R²τ²/2`, and for the flicker term the sum over its Gauss–Markov parts of
/// `(Var S₁ − Cov(S₁, S₂))/m²`, S₁, S₂ the sums of two adjacent blocks of m.
pub fn simulated_allan_variance(rate: f64, n: usize, noise: &GyroNoise, m: usize) -> f64 {
    let tau0 = 1.0 / rate;
    let mm = m as f64;
    let tau = mm * tau0;
    let mut avar = noise.angle_random_walk.powi(2) / tau
        + 3.0 * noise.quantization.powi(2) / (tau * tau)
        + noise.rate_random_walk.powi(2) * tau0 * (2.0 * mm * mm + 1.0) / (6.0 * mm)
        + noise.rate_ramp.powi(2) * tau * tau / 2.0;
    if noise.bias_instability > 0.0 {
        for (variance, phi) in flicker_parts(n, tau0, noise.bias_instability) {
            // Autocovariance c(k) = v φ^k: Var S₁ = Σ_{|k|<m} (m − |k|) c(k),
            // Cov(S₁, S₂) = Σ_{k=1}^{2m−1} min(k, 2m − k) c(k).
            let (mut var_s, mut cov, mut power) = (mm * variance, 0.0, 1.0);
            for k in 1..2 * m {
                power *= phi;
                let c = variance * power;
                if k < m {
                    var_s += 2.0 * (m - k) as f64 * c;
                }
                cov += k.min(2 * m - k) as f64 * c;
            }
            avar += (var_s - cov) / (mm * mm);
        }
    }
    avar
}

/// The Gauss–Markov parts of the flicker term: (variance, φ) of each, as [`add_flicker`] draws
/// them.
fn flicker_parts(n: usize, tau0: f64, b: f64) -> Vec<(f64, f64)> {
    let ratio = 10f64.powf(1.0 / POLES_PER_DECADE);
    let variance = b * b * ratio.ln() / std::f64::consts::PI;
    // From 0.3/τ₀ down to two decades below the record's lowest frequency.
    let lowest = 0.01 / (n as f64 * tau0);
    let mut corner = 0.3 / tau0;
    let mut parts = Vec::new();
    while corner > lowest {
        parts.push((
            variance,
            (-2.0 * std::f64::consts::PI * corner * tau0).exp(),
        ));
        corner /= ratio;
    }
    parts
}

/// The name [`simulate_gyro`]'s input errors carry.
const WHAT: &str = "allan::simulate_gyro";

/// Adds flicker rate noise of one-sided PSD `b²/(π f)` (see the module notes).
fn add_flicker(y: &mut [f64], tau0: f64, b: f64, rng: &mut Rng) {
    for (variance, phi) in flicker_parts(y.len(), tau0, b) {
        let drive = (variance * (1.0 - phi * phi)).sqrt();
        let mut g = variance.sqrt() * rng.normal(); // stationary start
        for v in y.iter_mut() {
            *v += g;
            g = phi * g + drive * rng.normal();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::allan::{allan_deviation, AllanOptions, Taus};

    /// The Allan variance of a record of `noise` against the model, at the given τ.
    fn ratios(noise: GyroNoise, rate: f64, n: usize, taus: &[f64], seed: u64) -> Vec<f64> {
        let y = simulate_gyro(rate, n, seed, &noise).unwrap();
        let options = AllanOptions {
            taus: Taus::Explicit(taus.to_vec()),
            confidence: None,
            ..AllanOptions::new(rate)
        };
        let curve = allan_deviation(&y, &options).unwrap();
        let (q, nn, b, k, r) = (
            noise.quantization,
            noise.angle_random_walk,
            noise.bias_instability,
            noise.rate_random_walk,
            noise.rate_ramp,
        );
        curve
            .tau
            .iter()
            .zip(&curve.dev)
            .map(|(t, d)| {
                let model = 3.0 * q * q / (t * t)
                    + nn * nn / t
                    + 2.0 * std::f64::consts::LN_2 / std::f64::consts::PI * b * b
                    + k * k * t / 3.0
                    + r * r * t * t / 2.0;
                d * d / model
            })
            .collect()
    }

    #[test]
    fn each_term_has_its_allan_variance() {
        let taus = [0.1, 1.0, 10.0, 30.0];
        let one = |noise: GyroNoise, tolerance: f64| {
            for (tau, r) in taus.iter().zip(ratios(noise, 100.0, 400_000, &taus, 3)) {
                assert!((r - 1.0).abs() < tolerance, "{noise:?} τ={tau}: ratio {r}");
            }
        };
        let none = GyroNoise::default();
        one(
            GyroNoise {
                angle_random_walk: 0.02,
                ..none
            },
            0.1,
        );
        one(
            GyroNoise {
                quantization: 1e-3,
                ..none
            },
            0.1,
        );
        one(
            GyroNoise {
                bias_instability: 0.5,
                ..none
            },
            0.1,
        );
        one(
            GyroNoise {
                rate_ramp: 1e-3,
                ..none
            },
            0.01,
        );
        // The random walk's variance is itself random: average a few records at shorter τ.
        let mean_ratio: f64 = (0..8)
            .map(|seed| {
                ratios(
                    GyroNoise {
                        rate_random_walk: 0.01,
                        ..none
                    },
                    100.0,
                    400_000,
                    &[1.0, 10.0],
                    seed,
                )
                .iter()
                .sum::<f64>()
                    / 2.0
            })
            .sum::<f64>()
            / 8.0;
        assert!(
            (mean_ratio - 1.0).abs() < 0.1,
            "rate random walk: {mean_ratio}"
        );
    }

    #[test]
    fn the_exact_allan_variance_is_the_model_where_the_model_holds() {
        let none = GyroNoise::default();
        let flicker = GyroNoise {
            bias_instability: 1.0,
            ..none
        };
        // Flat (2 ln2/π) B² from 2τ₀ to a quarter of the record, within −1.4 … +2.1 %.
        let flat = 2.0 * std::f64::consts::LN_2 / std::f64::consts::PI;
        for m in [2, 16, 256, 4096, 25_000] {
            let r = simulated_allan_variance(1.0, 100_000, &flicker, m) / flat;
            assert!((0.985..1.022).contains(&r), "m {m}: {r}");
        }
        let walk = GyroNoise {
            rate_random_walk: 0.5,
            ..none
        };
        // K²τ/3 at long τ (τ₀ = 0.01), and one step's variance over two at m = 1.
        let r = simulated_allan_variance(100.0, 1000, &walk, 10_000) / (0.25 * 100.0 / 3.0);
        assert!((r - 1.0).abs() < 1e-6, "{r}");
        let one = simulated_allan_variance(1.0, 1000, &walk, 1);
        assert!((one - 0.25 / 2.0).abs() < 1e-15, "{one}");
    }

    #[test]
    fn bad_coefficients_are_named() {
        let bad = GyroNoise {
            bias_instability: -1.0,
            ..GyroNoise::default()
        };
        let e = simulate_gyro(1.0, 10, 1, &bad).unwrap_err().to_string();
        assert!(e.contains("option `bias_instability`"), "{e}");
        assert!(simulate_gyro(0.0, 10, 1, &GyroNoise::default()).is_err());
        assert!(simulate_gyro(1.0, 0, 1, &GyroNoise::default()).is_err());
    }
}

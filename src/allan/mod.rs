//! Allan-type deviations of a gyro record (NIST SP 1065; allantools' conventions).
//!
//! Input is rate samples `y` (allantools' `'freq'`) or integrated angle `x` (`'phase'`), at
//! `rate` Hz (τ₀ = 1/rate). Rate input becomes phase as allantools does: the mean is removed
//! (which changes none of these deviations, only keeps a large bias from costing digits), then
//! `x_0 = 0`, `x_{i+1} = x_i + y_i τ₀`: N + 1 phase points. With L phase points, `τ = m τ₀`:
//! - `adev` / `oadev`: second differences `v_i = x_{i+2m} - 2x_{i+m} + x_i` at stride m or 1,
//!   `σ = √(Σ v_i² / (2n)) / τ`;
//! - `hdev` / `ohdev`: third differences `x_{i+3m} - 3x_{i+2m} + 3x_{i+m} - x_i`, stride m or 1,
//!   `σ = √(Σ v_i² / (6n)) / τ`;
//! - `mdev`: `σ² = Σ_j (Σ_{i=j}^{j+m-1} v_i)² / (2 m² τ² n)`, n = L - 3m + 1 (the inner sums by a
//!   running update, O(L) per τ);
//! - `tdev`: `τ · mdev / √3`.
//!
//! τ grids as allantools' `tau_generator`: `octave` (m = 2^k), `decade` (1, 2, 4 × 10^k), `all`
//! (every m: quadratic in n, bounded by [`MAX_DIFFERENCES`] operations), or explicit τ; m = round(τ·rate), kept while 0 < m < L, and a τ with n ≤ 1
//! differences is dropped. `error = σ/√n` is allantools' `deverr`. Noise identification and
//! confidence intervals: [`uncertainty`].

pub mod config;
#[cfg(test)]
mod coverage;
pub mod edf;
pub mod noise_model;
pub mod simulate;
pub mod terms;
pub mod uncertainty;
pub mod units;

use std::borrow::Cow;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::series::{check_series, try_collect, try_with_capacity, Scale};

/// Which deviation: `'adev'`, `'oadev'`, `'mdev'`, `'hdev'`, `'ohdev'` or `'tdev'`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// Non-overlapping Allan deviation.
    Adev,
    /// Overlapping Allan deviation.
    #[default]
    Oadev,
    /// Modified Allan deviation.
    Mdev,
    /// Non-overlapping Hadamard deviation.
    Hdev,
    /// Overlapping Hadamard deviation.
    Ohdev,
    /// Time deviation, τ·mdev/√3.
    Tdev,
}

/// Which τ values: `'octave'`, `'decade'`, `'all'` or an array of τ in seconds.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Taus {
    /// τ₀ · 2^k.
    #[default]
    Octave,
    /// τ₀ · {1, 2, 4} · 10^k.
    Decade,
    /// Every multiple of τ₀.
    All,
    /// These τ, in seconds.
    #[serde(untagged)]
    Explicit(Vec<f64>),
}

impl<'de> Deserialize<'de> for Taus {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Grid;
        impl<'de> serde::de::Visitor<'de> for Grid {
            type Value = Taus;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("'octave', 'decade', 'all' or an array of τ in seconds")
            }
            fn visit_str<E: serde::de::Error>(self, s: &str) -> std::result::Result<Taus, E> {
                match s {
                    "octave" => Ok(Taus::Octave),
                    "decade" => Ok(Taus::Decade),
                    "all" => Ok(Taus::All),
                    _ => Err(E::invalid_value(serde::de::Unexpected::Str(s), &self)),
                }
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<Taus, A::Error> {
                let mut taus = Vec::new();
                while let Some(t) = seq.next_element::<f64>()? {
                    taus.push(t);
                }
                Ok(Taus::Explicit(taus))
            }
        }
        d.deserialize_any(Grid)
    }
}

/// What the samples are: `'rate'` or `'phase'`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DataType {
    /// Angular-rate samples (allantools' `'freq'`).
    #[default]
    Rate,
    /// Integrated angle (allantools' `'phase'`).
    Phase,
}

/// What to compute: [`AllanOptions::new`] gives the API's defaults (oadev, octave τ, rate data,
/// 68.3 % intervals). `rate` is required.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct AllanOptions {
    /// Sample rate, Hz.
    pub rate: f64,
    /// Which deviation.
    #[serde(default)]
    pub kind: Kind,
    /// Which τ.
    #[serde(default)]
    pub taus: Taus,
    /// Rate samples or integrated angle.
    #[serde(default)]
    pub data_type: DataType,
    /// Confidence of the χ² intervals; `None` (a `null`) computes the deviations alone
    /// (allantools' `oadev` and friends), skipping noise identification and degrees of freedom.
    #[serde(default = "one_sigma")]
    pub confidence: Option<f64>,
}

fn one_sigma() -> Option<f64> {
    Some(uncertainty::ONE_SIGMA)
}

impl AllanOptions {
    /// oadev over octave τ of rate samples at `rate` Hz, with 1σ (68.3 %) intervals.
    pub fn new(rate: f64) -> Self {
        AllanOptions {
            rate,
            kind: Kind::Oadev,
            taus: Taus::Octave,
            data_type: DataType::Rate,
            confidence: one_sigma(),
        }
    }
}

/// A deviation per τ, with its uncertainty. Read back (from a report, or from JS) a value that
/// does not exist may be `null`; it becomes NaN.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AllanCurve {
    /// Which deviation this is.
    pub kind: Kind,
    /// The sample rate, Hz (τ = m/rate).
    pub rate: f64,
    /// τ in seconds.
    pub tau: Vec<f64>,
    /// The deviation, in the unit of the rate samples.
    pub dev: Vec<f64>,
    /// `dev / √count` (allantools' `deverr`).
    #[serde(default, deserialize_with = "nullable_floats")]
    pub error: Vec<f64>,
    /// Number of differences averaged.
    pub count: Vec<usize>,
    /// The power-law exponent α of the rate noise (2 white phase … −2 random-walk rate) the
    /// interval at each τ assumes, empty without intervals: of the classes in `alpha_range`,
    /// the one with the fewest degrees of freedom, the widest interval.
    #[serde(default)]
    pub alpha: Vec<i32>,
    /// Whether the data left `alpha` the only class at each τ (`alphaIdentified`): the lag-1
    /// estimate, from at least 30 averaged values, within two of its standard deviations of no
    /// other class. Empty without intervals (and in curves written before it existed).
    #[serde(default, rename = "alphaIdentified")]
    pub alpha_identified: Vec<bool>,
    /// The classes of α the interval at each τ chose from, `[lowest, highest]` (`alphaRange`):
    /// those within two standard deviations of the lag-1 estimate (clamped to the range the kind
    /// converges for), or `[-2, 2]` where fewer than 30 averaged values remain. Empty without
    /// intervals (and in curves written before it existed).
    #[serde(default, rename = "alphaRange")]
    pub alpha_range: Vec<[i32; 2]>,
    /// Greenhall's equivalent degrees of freedom (NaN where his algorithm does not apply).
    #[serde(default, deserialize_with = "nullable_floats")]
    pub edf: Vec<f64>,
    /// The χ² interval at `confidence`: lower end (NaN without an EDF).
    #[serde(default, deserialize_with = "nullable_floats")]
    pub low: Vec<f64>,
    /// Upper end.
    #[serde(default, deserialize_with = "nullable_floats")]
    pub high: Vec<f64>,
    /// The confidence of `low`…`high` (NaN without intervals).
    #[serde(default = "no_value", deserialize_with = "nullable_float")]
    pub confidence: f64,
}

impl AllanCurve {
    /// Checks that a curve read back is one: τ, deviations and counts of one length, each τ
    /// positive, each deviation finite and ≥ 0, each count at least 1; the optional columns
    /// empty or of that length.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the column and the first bad index.
    pub fn check(&self, what: &'static str) -> Result<()> {
        let n = self.tau.len();
        let bad = |message: String| Err(Error::InvalidInput { what, message });
        for (name, len) in [("dev", self.dev.len()), ("count", self.count.len())] {
            if len != n {
                return bad(format!("the curve has {n} τ but {len} values of {name}"));
            }
        }
        for (name, len) in [
            ("error", self.error.len()),
            ("alpha", self.alpha.len()),
            ("alphaIdentified", self.alpha_identified.len()),
            ("alphaRange", self.alpha_range.len()),
            ("edf", self.edf.len()),
            ("low", self.low.len()),
            ("high", self.high.len()),
        ] {
            if len != 0 && len != n {
                return bad(format!("the curve has {n} τ but {len} values of {name}"));
            }
        }
        if !(self.rate > 0.0 && self.rate.is_finite()) {
            return bad(format!(
                "the curve's rate must be positive (Hz), found {}",
                self.rate
            ));
        }
        if let Some(i) = self.tau.iter().position(|t| !(*t > 0.0 && t.is_finite())) {
            return bad(format!("tau[{i}] = {} is not a positive τ", self.tau[i]));
        }
        if let Some(i) = self.dev.iter().position(|d| !(*d >= 0.0 && d.is_finite())) {
            return bad(format!("dev[{i}] = {} is not a deviation", self.dev[i]));
        }
        if let Some(i) = self.count.iter().position(|&c| c == 0) {
            return bad(format!("count[{i}] = 0: no differences were averaged"));
        }
        Ok(())
    }
}

/// A value that does not exist.
pub(crate) fn no_value() -> f64 {
    f64::NAN
}

/// A number, or `null` for one that does not exist (NaN).
pub(crate) fn nullable_float<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// Numbers, `null` for those that do not exist (NaN).
pub(crate) fn nullable_floats<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Vec<f64>, D::Error> {
    let values = Vec::<Option<f64>>::deserialize(d)?;
    Ok(values.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}

/// The deviation of `data` as `options` say, with noise type, degrees of freedom and χ²
/// intervals per τ unless `options.confidence` is `None`.
///
/// ```
/// use gyrokit::allan::{allan_deviation, AllanOptions, Taus};
/// // White rate noise: the Allan deviation falls as τ^(-1/2).
/// let mut rng = gyrokit::random::Rng::new(1);
/// let y: Vec<f64> = (0..100_000).map(|_| rng.normal()).collect();
/// let options = AllanOptions { taus: Taus::Explicit(vec![1.0, 100.0]), ..AllanOptions::new(1.0) };
/// let a = allan_deviation(&y, &options)?;
/// assert!((a.dev[0] / a.dev[1] - 10.0).abs() < 0.5);
/// assert_eq!(a.alpha, [0, 0]); // white rate noise, identified
/// assert!(a.low[1] < a.dev[1] && a.dev[1] < a.high[1]);
/// # Ok::<(), gyrokit::Error>(())
/// ```
///
/// # Errors
/// [`Error::InvalidInput`] for fewer than 3 samples, a non-finite one, or a constant record (rate
/// data all equal, phase data rising by one step); [`Error::InvalidOption`]
/// for a rate that is not positive, a confidence outside (0, 1), or a grid that leaves no τ.
pub fn allan_deviation(data: &[f64], options: &AllanOptions) -> Result<AllanCurve> {
    check_options(data, options)?;
    let rate = options.rate;
    let scale = Scale::of(data);
    // The deviations are computed at unit scale (data · 2^-e, τ₀ = 1) and scaled back.
    let phase = phase_of(data, options.data_type, scale)?;
    let intervals = options.confidence.is_some();
    let factors = tau_grid(
        phase.len(),
        data.len(),
        rate,
        &options.taus,
        options.kind,
        intervals,
    )?;
    let deviations = sweep(&phase, &factors, 1.0, options.kind);
    let mut curve = AllanCurve {
        kind: options.kind,
        rate,
        tau: Vec::new(),
        dev: Vec::new(),
        error: Vec::new(),
        count: Vec::new(),
        alpha: Vec::new(),
        alpha_identified: Vec::new(),
        alpha_range: Vec::new(),
        edf: Vec::new(),
        low: Vec::new(),
        high: Vec::new(),
        confidence: options.confidence.unwrap_or(f64::NAN),
    };
    let ms = keep_defined(&mut curve, &factors, deviations);
    if curve.tau.is_empty() {
        return Err(Error::InvalidOption {
            name: "taus".into(),
            message: format!("no τ of the grid fits a record of {} samples", data.len()),
        });
    }
    if let Some(&tau) = curve.tau.iter().find(|t| !t.is_finite()) {
        return Err(Error::InvalidOption {
            name: "rate".into(),
            message: format!("{rate} Hz makes τ = m/rate {tau}: beyond f64's range"),
        });
    }
    if let Some(confidence) = options.confidence {
        uncertainty::fill_intervals(
            &mut curve,
            &ms,
            data,
            phase.len(),
            options.data_type,
            confidence,
        );
    }
    scale_back(&mut curve, scale, options.data_type)?;
    Ok(curve)
}

/// Brings the deviations of the unit-scale computation (data · 2^-e, τ₀ = 1) to the data's units:
/// a rate deviation does not depend on τ₀, a phase one scales by the rate, `tdev` (a phase
/// quantity) by one over it, and all by `2^e`.
fn scale_back(curve: &mut AllanCurve, scale: Scale, data_type: DataType) -> Result<()> {
    let mut factor = 1.0;
    if data_type == DataType::Phase {
        factor *= curve.rate;
    }
    if curve.kind == Kind::Tdev {
        factor /= curve.rate;
    }
    let (scale, m) = scale.times(factor);
    for values in [
        &mut curve.dev,
        &mut curve.error,
        &mut curve.low,
        &mut curve.high,
    ] {
        for v in values.iter_mut() {
            *v = scale.up(*v * m, 1, WHAT, "the deviation")?;
        }
    }
    Ok(())
}

/// The name [`allan_deviation`]'s input errors carry.
const WHAT: &str = "allan::allan_deviation";

/// At least 3 samples that are not constant, a positive finite rate, a confidence in (0, 1) if
/// any. (The samples' finiteness is checked with the phase, where it costs no extra pass.)
fn check_options(data: &[f64], options: &AllanOptions) -> Result<()> {
    if data.len() < 3 {
        check_series(WHAT, "y", data, 3)?;
    }
    let rate = options.rate;
    if !(rate > 0.0 && rate.is_finite()) {
        return Err(Error::InvalidOption {
            name: "rate".into(),
            message: format!("the sample rate must be positive (Hz), found {rate}"),
        });
    }
    // A stuck sensor: every deviation would be 0, a calm curve with intervals of width 0.
    // (Exact equality: the scan stops at the first sample that differs.)
    let constant = match options.data_type {
        DataType::Rate => data.iter().all(|&v| v == data[0]),
        DataType::Phase => {
            let step = data[1] - data[0];
            data.windows(2).all(|w| w[1] - w[0] == step)
        }
    };
    if constant {
        let what = match options.data_type {
            DataType::Rate => format!("y is constant (every sample is {})", data[0]),
            DataType::Phase => format!(
                "y (phase) rises by the same {} every sample: the rate is constant",
                data[1] - data[0]
            ),
        };
        return Err(Error::InvalidInput {
            what: WHAT,
            message: format!("{what}; there is no noise to analyse (a stuck sensor?)"),
        });
    }
    if let Some(c) = options.confidence {
        if !(c > 0.0 && c < 1.0) {
            return Err(Error::InvalidOption {
                name: "confidence".into(),
                message: format!("expected a probability in (0, 1), found {c}"),
            });
        }
    }
    Ok(())
}

/// The phase of `data` at unit scale (`data · 2^-e`, τ₀ = 1): phase data in place when already
/// at unit scale (checked), else a scaled copy; rate data integrated about their mean (the only
/// copy). Refused when a value is not finite.
fn phase_of(data: &[f64], data_type: DataType, scale: Scale) -> Result<Cow<'_, [f64]>> {
    let f = scale.down();
    match data_type {
        DataType::Phase => {
            check_series(WHAT, "y", data, 3)?;
            if f == 1.0 {
                Ok(Cow::Borrowed(data))
            } else {
                let phase = data.iter().map(|v| v * f);
                Ok(Cow::Owned(try_collect(
                    data.len(),
                    phase,
                    WHAT,
                    "the phase",
                )?))
            }
        }
        DataType::Rate => {
            // A finite sum means every value is finite: the scan for the bad one runs only then.
            let centre = sum(data, f) / data.len() as f64;
            if !centre.is_finite() {
                check_series(WHAT, "y", data, 3)?;
            }
            rate_to_phase(data, f, centre).map(Cow::Owned)
        }
    }
}

/// The averaging factors of `taus` for `phase_len` phase points ([`averaging_factors`]) that
/// give `kind` more than one difference, refused when their passes over the record would
/// exceed [`MAX_DIFFERENCES`] (`samples`, the record's length, is named in the refusal).
fn tau_grid(
    phase_len: usize,
    samples: usize,
    rate: f64,
    taus: &Taus,
    kind: Kind,
    intervals: bool,
) -> Result<Vec<usize>> {
    let mut factors = averaging_factors(phase_len, rate, taus);
    factors.retain(|&m| differences(kind, phase_len, m) > 1);
    // Every τ costs a pass over the record, and its noise identification (with intervals,
    // while 30 block means remain) another: `all` is quadratic.
    let work: f64 = factors
        .iter()
        .map(|&m| {
            let identification = intervals && samples / m >= 30;
            phase_len.saturating_sub(2 * m) as f64
                + if identification { samples as f64 } else { 0.0 }
        })
        .sum();
    if work > MAX_DIFFERENCES {
        return Err(Error::InvalidOption {
            name: "taus".into(),
            message: format!(
                "{} τ on {} samples would take {work:.1e} operations (about {:.0} s); \
                 the limit is {MAX_DIFFERENCES:.0e}: use 'octave', 'decade' or fewer τ",
                factors.len(),
                samples,
                work * 3e-9
            ),
        });
    }
    Ok(factors)
}

/// How many differences `kind` averages at factor m on `len` phase points (as [`sweep`] counts
/// them): the starts of the second (Allan) or third (Hadamard, modified) differences of span m,
/// every one or every m-th.
fn differences(kind: Kind, len: usize, m: usize) -> usize {
    match kind {
        Kind::Oadev => len.saturating_sub(2 * m),
        Kind::Ohdev => len.saturating_sub(3 * m),
        Kind::Mdev | Kind::Tdev if len > 3 * m => len + 1 - 3 * m,
        Kind::Mdev | Kind::Tdev => 0,
        Kind::Adev => len.saturating_sub(2 * m).div_ceil(m),
        Kind::Hdev => len.saturating_sub(3 * m).div_ceil(m),
    }
}

/// The deviation of `kind` and its number of differences at each averaging factor.
fn sweep(phase: &[f64], factors: &[usize], rate: f64, kind: Kind) -> Vec<(f64, usize)> {
    match kind {
        // The overlapping kinds, the common and costly ones: every τ in one sweep.
        Kind::Oadev => overlapping_deviations(phase, factors, rate, [1.0, -2.0, 1.0]),
        Kind::Ohdev => overlapping_deviations(phase, factors, rate, [-1.0, 3.0, -3.0, 1.0]),
        _ => factors
            .iter()
            .map(|&m| {
                let tau = m as f64 / rate;
                match kind {
                    Kind::Adev => strided_deviation(phase, m, 2, tau),
                    Kind::Hdev => strided_deviation(phase, m, 3, tau),
                    Kind::Mdev => modified(phase, m, tau),
                    _ => {
                        let (mdev, n) = modified(phase, m, tau);
                        (tau * mdev / 3f64.sqrt(), n)
                    }
                }
            })
            .collect(),
    }
}

/// Appends to `curve` the τ with more than one difference (τ, deviation, `deverr`, count);
/// returns their averaging factors.
fn keep_defined(
    curve: &mut AllanCurve,
    factors: &[usize],
    deviations: Vec<(f64, usize)>,
) -> Vec<usize> {
    let mut ms = Vec::new();
    for (&m, (dev, n)) in factors.iter().zip(deviations) {
        if n > 1 {
            ms.push(m);
            curve.tau.push(m as f64 / curve.rate);
            curve.dev.push(dev);
            curve.error.push(dev / (n as f64).sqrt());
            curve.count.push(n);
        }
    }
    ms
}

/// The most operations one call does: differences (`all` costs about n²/4 of them) and, with
/// intervals, a pass per τ for the noise identification while 30 block means remain (n per τ,
/// so n²/30 for `all`), about 3 ns each in the wasm build (report case 693: 29 s at n = 2e5
/// under the old limit of 1e10). So `all` runs to about 59 000 samples with intervals and
/// 63 000 without (about 3 s).
pub const MAX_DIFFERENCES: f64 = 1e9;

/// `x_0 = 0`, `x_{i+1} = x_i + (y_i · f - centre)` (τ₀ = 1, f the unit scale). Any centre near
/// the mean does: the deviations do not depend on it, it only keeps a large bias from costing
/// digits.
fn rate_to_phase(y: &[f64], f: f64, centre: f64) -> Result<Vec<f64>> {
    let mut phase = try_with_capacity(y.len().saturating_add(1), WHAT, "the phase")?;
    phase.push(0.0);
    let mut x = 0.0;
    phase.extend(y.iter().map(|v| {
        x += v * f - centre;
        x
    }));
    Ok(phase)
}

/// Σ x·f in four lanes (which vectorise); NaN or ±∞ when any value is not finite.
fn sum(x: &[f64], f: f64) -> f64 {
    let mut lanes = [0.0; 4];
    let mut blocks = x.chunks_exact(4);
    for block in &mut blocks {
        for (lane, v) in lanes.iter_mut().zip(block) {
            *lane += v * f;
        }
    }
    (lanes[0] + lanes[1])
        + (lanes[2] + lanes[3])
        + blocks.remainder().iter().map(|v| v * f).sum::<f64>()
}

/// The averaging factors m of the grid for L phase points: sorted, unique, 0 < m < L.
fn averaging_factors(len: usize, rate: f64, taus: &Taus) -> Vec<usize> {
    let mut ms: Vec<usize> = match taus {
        Taus::All => (1..len).collect(),
        Taus::Octave => {
            let top = (len as f64).log2().floor() as u32;
            (0..=top).map(|k| 1usize << k).collect()
        }
        Taus::Decade => {
            let top = (len as f64).log10().floor() as u32;
            (0..=top)
                .flat_map(|k| [1, 2, 4].map(|f| f * 10usize.pow(k)))
                .collect()
        }
        Taus::Explicit(taus) => taus
            .iter()
            .filter(|t| t.is_finite() && **t > 0.0)
            .map(|t| (t * rate).round() as usize)
            .collect(),
    };
    ms.retain(|&m| m > 0 && m < len);
    ms.sort_unstable();
    ms.dedup();
    ms
}

/// Non-overlapping second (`order` 2) or third (`order` 3) differences of span m, starts
/// 0, m, 2m, …: `σ = √(Σ v² / (c n)) / τ`, c = 2 or 6.
fn strided_deviation(x: &[f64], m: usize, order: usize, tau: f64) -> (f64, usize) {
    if x.len() <= order * m {
        return (f64::NAN, 0);
    }
    let mut sum = 0.0;
    let mut n = 0;
    for i in (0..x.len() - order * m).step_by(m) {
        let v = if order == 2 {
            x[i + 2 * m] - 2.0 * x[i + m] + x[i]
        } else {
            x[i + 3 * m] - 3.0 * x[i + 2 * m] + 3.0 * x[i + m] - x[i]
        };
        sum += v * v;
        n += 1;
    }
    let c = if order == 2 { 2.0 } else { 6.0 };
    ((sum / (c * n as f64)).sqrt() / tau, n)
}

/// The overlapping deviation with difference coefficients `c` (K = 3: Allan, 4: Hadamard) at
/// every m of `ms`: `σ = √(Σᵢ vᵢ² / (c n)) / τ`, `vᵢ = Σⱼ cⱼ x_{i+jm}`, c = 2 or 6, every start i.
///
/// One sweep over blocks of starts serves all m: within a block, the segments the m read
/// (offsets 0, m, 2m, … — shared between octave m) stay in cache, where one pass per m would
/// stream the whole record from memory again for each τ.
fn overlapping_deviations<const K: usize>(
    x: &[f64],
    ms: &[usize],
    rate: f64,
    c: [f64; K],
) -> Vec<(f64, usize)> {
    const BLOCK: usize = 2048;
    let counts: Vec<usize> = ms
        .iter()
        .map(|&m| x.len().saturating_sub((K - 1) * m))
        .collect();
    let longest = counts.iter().copied().max().unwrap_or(0);
    let mut sums = vec![0.0; ms.len()];
    for start in (0..longest).step_by(BLOCK) {
        for ((sum, &m), &n) in sums.iter_mut().zip(ms).zip(&counts) {
            if start < n {
                *sum += sum_of_squares(x, m, c, start, (start + BLOCK).min(n));
            }
        }
    }
    let scale = if K == 3 { 2.0 } else { 6.0 };
    ms.iter()
        .zip(counts)
        .zip(sums)
        .map(|((&m, n), sum)| {
            if n == 0 {
                (f64::NAN, 0)
            } else {
                ((sum / (scale * n as f64)).sqrt() * rate / m as f64, n)
            }
        })
        .collect()
}

/// `Σ_{i=start}^{end-1} (Σ_j c_j x_{i+jm})²`: the hot loop. Each lane is a slice of the same
/// length (no bounds checks inside) and four partial sums keep the additions from waiting on
/// one another; it vectorises (f64x2 in wasm).
fn sum_of_squares<const K: usize>(
    x: &[f64],
    m: usize,
    c: [f64; K],
    start: usize,
    end: usize,
) -> f64 {
    const W: usize = 4;
    let n = end - start;
    let lanes: [&[f64]; K] = std::array::from_fn(|j| &x[start + j * m..end + j * m]);
    let mut acc = [0.0; W];
    for b in 0..n / W {
        let block: [&[f64; W]; K] =
            std::array::from_fn(|j| lanes[j][W * b..W * b + W].try_into().unwrap_or(&[0.0; W]));
        for (k, a) in acc.iter_mut().enumerate() {
            // Starting from the first term, not from 0.0 (which cannot be folded away).
            let mut v = c[0] * block[0][k];
            for j in 1..K {
                v += c[j] * block[j][k];
            }
            *a += v * v;
        }
    }
    let tail: f64 = (n - n % W..n)
        .map(|i| {
            let v: f64 = (0..K).map(|j| c[j] * lanes[j][i]).sum();
            v * v
        })
        .sum();
    acc.iter().sum::<f64>() + tail
}

/// The modified Allan deviation: the window sums `S_j = Σ_{i=j}^{j+m-1} v_i` by
/// `S_{j+1} = S_j + (x_{j+3m} - 3x_{j+2m} + 3x_{j+m} - x_j)`, n = L - 3m + 1 windows.
fn modified(x: &[f64], m: usize, tau: f64) -> (f64, usize) {
    if x.len() < 3 * m + 1 {
        return (f64::NAN, 0);
    }
    let n = x.len() - 3 * m + 1;
    let mut s: f64 = (0..m).map(|i| x[i + 2 * m] - 2.0 * x[i + m] + x[i]).sum();
    let mut sum = s * s;
    for j in 0..n - 1 {
        s += x[j + 3 * m] - 3.0 * x[j + 2 * m] + 3.0 * x[j + m] - x[j];
        sum += s * s;
    }
    let mm = m as f64;
    ((sum / (2.0 * mm * mm * tau * tau * n as f64)).sqrt(), n)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The definitions, term by term (O(N·m)): the oracle for the fast paths.
    fn naive(x: &[f64], m: usize, kind: Kind, tau: f64) -> f64 {
        let l = x.len();
        let second = |i: usize| x[i + 2 * m] - 2.0 * x[i + m] + x[i];
        let third = |i: usize| x[i + 3 * m] - 3.0 * x[i + 2 * m] + 3.0 * x[i + m] - x[i];
        let rms = |values: Vec<f64>, c: f64| {
            (values.iter().map(|v| v * v).sum::<f64>() / (c * values.len() as f64)).sqrt() / tau
        };
        match kind {
            Kind::Adev => rms((0..l - 2 * m).step_by(m).map(second).collect(), 2.0),
            Kind::Oadev => rms((0..l - 2 * m).map(second).collect(), 2.0),
            Kind::Hdev => rms((0..l - 3 * m).step_by(m).map(third).collect(), 6.0),
            Kind::Ohdev => rms((0..l - 3 * m).map(third).collect(), 6.0),
            Kind::Mdev | Kind::Tdev => {
                let n = l - 3 * m + 1;
                let sums: Vec<f64> = (0..n).map(|j| (j..j + m).map(second).sum()).collect();
                let mdev = (sums.iter().map(|s| s * s).sum::<f64>()
                    / (2.0 * (m * m) as f64 * tau * tau * n as f64))
                    .sqrt();
                if kind == Kind::Tdev {
                    tau * mdev / 3f64.sqrt()
                } else {
                    mdev
                }
            }
        }
    }

    #[test]
    fn fast_paths_equal_the_definitions() {
        let mut rng = crate::random::Rng::new(9);
        let y: Vec<f64> = (0..3000).map(|_| rng.normal()).collect();
        // The phase with τ₀ = 1/rate = 0.5 (the definitions' units).
        let x = rate_to_phase(&y, 0.5, 0.5 * crate::series::mean(&y)).unwrap();
        for kind in [
            Kind::Adev,
            Kind::Oadev,
            Kind::Mdev,
            Kind::Hdev,
            Kind::Ohdev,
            Kind::Tdev,
        ] {
            let options = AllanOptions {
                kind,
                rate: 2.0,
                ..AllanOptions::new(2.0)
            };
            let curve = allan_deviation(&y, &options).unwrap();
            for (tau, dev) in curve.tau.iter().zip(&curve.dev) {
                let m = (tau * 2.0).round() as usize;
                let want = naive(&x, m, kind, *tau);
                assert!(
                    (dev - want).abs() <= 1e-12 * want,
                    "{kind:?} m={m}: {dev} vs {want}"
                );
            }
        }
    }

    #[test]
    fn a_large_bias_changes_nothing() {
        let mut rng = crate::random::Rng::new(4);
        let y: Vec<f64> = (0..10_000).map(|_| 1e-3 * rng.normal()).collect();
        let biased: Vec<f64> = y.iter().map(|v| v + 1e3).collect();
        for kind in [Kind::Oadev, Kind::Mdev, Kind::Ohdev] {
            let options = AllanOptions {
                kind,
                ..AllanOptions::new(1.0)
            };
            let a = allan_deviation(&y, &options).unwrap();
            let b = allan_deviation(&biased, &options).unwrap();
            for (u, v) in a.dev.iter().zip(&b.dev) {
                assert!((u - v).abs() <= 1e-6 * u, "{kind:?}: {u} vs {v}");
            }
        }
    }

    #[test]
    fn all_is_bounded() {
        let y: Vec<f64> = (0..300_000).map(|k| f64::from(k % 7)).collect();
        let all = AllanOptions {
            taus: Taus::All,
            confidence: None,
            ..AllanOptions::new(1.0)
        };
        let e = allan_deviation(&y, &all).unwrap_err().to_string();
        assert!(e.contains("'octave'"), "{e}");
        // The τ it would return (m < L/2 on L = 300 001 phase points), not every m < L.
        assert!(e.contains("149999 τ on 300000 samples"), "{e}");
        let small = allan_deviation(&y[..2000], &all).unwrap();
        assert_eq!(small.tau.len(), 999);
    }

    #[test]
    fn the_grid_keeps_the_factors_the_sweep_keeps() {
        // `differences` decides which τ cost a pass (and count in a refusal): it must count as
        // the sweep does.
        let mut rng = crate::random::Rng::new(6);
        for len in [10, 11, 12, 13, 49, 50, 64, 97] {
            let x: Vec<f64> = (0..len).map(|_| rng.normal()).collect();
            let ms: Vec<usize> = (1..len).collect();
            for kind in [
                Kind::Adev,
                Kind::Oadev,
                Kind::Mdev,
                Kind::Hdev,
                Kind::Ohdev,
                Kind::Tdev,
            ] {
                for (&m, (_, n)) in ms.iter().zip(sweep(&x, &ms, 1.0, kind)) {
                    assert_eq!(differences(kind, len, m), n, "{kind:?} len {len} m {m}");
                }
            }
        }
    }

    #[test]
    fn a_constant_record_is_refused() {
        let stuck = vec![0.4; 1000];
        let e = allan_deviation(&stuck, &AllanOptions::new(100.0)).unwrap_err();
        assert!(e.to_string().contains("y is constant"), "{e}");
        let ramp: Vec<f64> = (0..1000).map(|k| 0.5 * f64::from(k)).collect();
        let phase = AllanOptions {
            data_type: DataType::Phase,
            ..AllanOptions::new(100.0)
        };
        let e = allan_deviation(&ramp, &phase).unwrap_err();
        assert!(e.to_string().contains("the rate is constant"), "{e}");
        // One sample off is a record (a quantised sensor's rare step).
        let mut blip = stuck.clone();
        blip[500] = 0.45;
        assert!(allan_deviation(&blip, &AllanOptions::new(100.0)).is_ok());
        assert!(allan_deviation(&ramp, &AllanOptions::new(100.0)).is_ok());
    }

    #[test]
    fn grids_and_errors() {
        assert_eq!(
            averaging_factors(1001, 1.0, &Taus::Octave),
            [1, 2, 4, 8, 16, 32, 64, 128, 256, 512]
        );
        assert_eq!(
            averaging_factors(1001, 1.0, &Taus::Decade),
            [1, 2, 4, 10, 20, 40, 100, 200, 400, 1000]
        );
        assert_eq!(
            averaging_factors(10, 2.0, &Taus::Explicit(vec![0.5, 1.0, 1.2, 9.0])),
            [1, 2]
        );
        assert!(allan_deviation(&[1.0, 2.0, 3.0], &AllanOptions::new(0.0)).is_err());
        let bad_confidence = AllanOptions {
            confidence: Some(1.0),
            ..AllanOptions::new(1.0)
        };
        assert!(allan_deviation(&[1.0, 2.0, 3.0, 4.0], &bad_confidence).is_err());
        assert!(serde_json::from_str::<Kind>("\"avar\"").is_err());
    }
}

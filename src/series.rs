//! Preparing a series: summary statistics and differencing.
//!
//! [`describe`] gives the moments of Table 1 of the paper and more:
//! with `m̄ = (1/n) Σ x_i` and central sums `S_k = Σ (x_i - m̄)^k`,
//! - `variance = S_2 / (n - 1)` (unbiased, numpy `var(ddof=1)`), `std = √variance`;
//! - `skewness = (S_3/n) / (S_2/n)^{3/2}` (biased g1, scipy `skew`);
//! - `kurtosis = (S_4/n) / (S_2/n)^2 - 3` (excess, biased, scipy `kurtosis`).
//!
//! The mean is a compensated (Neumaier) sum and the central sums are taken about it in a second
//! pass, with the usual correction `S_2 - (Σ d_i)^2 / n`, so that a large constant offset (a gyro
//! bias of 1e3 °/h on noise of 1e-3) does not cost digits.
//!
//! [`difference`] is the paper's first difference (Fig. 1), of any order:
//! `∇x(k) = x(k) - x(k-1)`, applied `order` times. [`demean`] removes the mean and [`detrend`]
//! the least-squares line `a + b·k` (fitted about the centre of the record, so that long records
//! lose no digits).

use serde::Serialize;

use crate::error::{Error, Result};

/// Summary statistics of a series.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Description {
    /// Number of values.
    pub n: usize,
    /// Arithmetic mean.
    pub mean: f64,
    /// Variance with divisor n - 1.
    pub variance: f64,
    /// √variance.
    pub std: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Biased sample skewness g1; `None` (a `null`) for a constant series, where it is 0/0.
    pub skewness: Option<f64>,
    /// Biased excess kurtosis g2; `None` (a `null`) for a constant series.
    pub kurtosis: Option<f64>,
    /// Why a field is `None`, when one is.
    pub note: Option<&'static str>,
}

/// Summary statistics of `x`.
///
/// The moments are computed on `x · 2^-e` (exact), with `2^e` the scale of `max |x|`, and scaled
/// back (the mean and std by `2^e`, the variance by `2^2e`), so that any finite record gives its
/// moments to rounding, whatever its scale.
///
/// ```
/// let d = gyrokit::series::describe(&[1.0, 2.0, 3.0, 4.0]).unwrap();
/// assert_eq!((d.n, d.mean, d.min, d.max), (4, 2.5, 1.0, 4.0));
/// assert!((d.variance - 5.0 / 3.0).abs() < 1e-15);
/// ```
///
/// # Errors
/// [`Error::InvalidInput`] when `x` has fewer than two values or a value that is not finite, or
/// when the variance (or std) of `x` lies beyond f64's range ("values too large for the
/// variance", e.g. a spread of 1e200; "values too small", a spread of 1e-200).
pub fn describe(x: &[f64]) -> Result<Description> {
    const WHAT: &str = "series::describe";
    check_series(WHAT, "x", x, 2)?;
    let scale = Scale::of(x);
    let f = scale.down();
    let n = x.len() as f64;
    let mean = scaled_mean(x, f);
    // Four lanes of sums (their chains of additions run side by side: 4× faster on a 4.4 M
    // column), added at the end.
    let mut lanes = [[0.0_f64; 4]; 4];
    let (mut low, mut high) = ([f64::INFINITY; 4], [f64::NEG_INFINITY; 4]);
    let mut moments = |lane: usize, v: f64| {
        let d = v * f - mean;
        let d2 = d * d;
        let s = &mut lanes[lane];
        s[0] += d;
        s[1] += d2;
        s[2] += d2 * d;
        s[3] += d2 * d2;
        // Comparisons, not f64::min/max (whose NaN rule costs a select chain in wasm; the
        // values are finite).
        if v < low[lane] {
            low[lane] = v;
        }
        if v > high[lane] {
            high[lane] = v;
        }
    };
    let mut blocks = x.chunks_exact(4);
    for block in &mut blocks {
        for (lane, &v) in block.iter().enumerate() {
            moments(lane, v);
        }
    }
    for &v in blocks.remainder() {
        moments(0, v);
    }
    let total = |k: usize| (lanes[0][k] + lanes[1][k]) + (lanes[2][k] + lanes[3][k]);
    let (s1, s2, s3, s4) = (total(0), total(1), total(2), total(3));
    let min = low.into_iter().fold(f64::INFINITY, f64::min);
    let max = high.into_iter().fold(f64::NEG_INFINITY, f64::max);
    // Correction for the rounding of the mean (Chan, Golub & LeVeque's corrected two-pass).
    let s2 = s2 - s1 * s1 / n;
    let variance = s2 / (n - 1.0);
    let m2 = s2 / n;
    let (skewness, kurtosis, note) = if m2 > 0.0 {
        (
            Some(s3 / n / m2.powf(1.5)),
            Some(s4 / n / (m2 * m2) - 3.0),
            None,
        )
    } else {
        (
            None,
            None,
            Some("x is constant: its skewness and kurtosis are 0/0, undefined"),
        )
    };
    Ok(Description {
        n: x.len(),
        mean: scale.up(mean, 1, WHAT, "the mean")?,
        variance: scale.up(variance, 2, WHAT, "the variance")?,
        std: scale.up(variance.sqrt(), 1, WHAT, "the standard deviation")?,
        min,
        max,
        skewness,
        kurtosis,
        note,
    })
}

/// The `order`-th difference of `x`: `n - order` values.
///
/// ```
/// let d = gyrokit::series::difference(&[1.0, 4.0, 9.0, 16.0], 2).unwrap();
/// assert_eq!(d, vec![2.0, 2.0]);
/// ```
///
/// # Errors
/// [`Error::InvalidInput`] when `order >= x.len()`, a value is not finite, or a difference
/// overflows f64 (`[-1.7e308, 1.7e308]`: "values too large for the difference").
pub fn difference(x: &[f64], order: usize) -> Result<Vec<f64>> {
    const WHAT: &str = "series::difference";
    check_series(WHAT, "x", x, order.saturating_add(1))?;
    let scale = Scale::of(x);
    let f = scale.down();
    let mut out = try_collect(
        x.len(),
        x.iter().map(|v| v * f),
        WHAT,
        "the differenced series",
    )?;
    for _ in 0..order {
        for i in 0..out.len() - 1 {
            out[i] = out[i + 1] - out[i];
        }
        out.pop();
    }
    // A pass can double the largest value, so a high order overflows even at unit scale; once
    // it has, ∞ − ∞ is NaN, which is never finite again (the report's case #834 read "x has NaN
    // at index 0" from the step after).
    if let Some(i) = out.iter().position(|v| !v.is_finite()) {
        return Err(Error::InvalidInput {
            what: WHAT,
            message: format!(
                "values too large for the difference of order {order}: value {i} overflows f64 \
                 (each differencing can double the largest value); take a lower order"
            ),
        });
    }
    scale.up_all(&mut out, 1, WHAT, "the difference")?;
    Ok(out)
}

/// The mean of `x` as a compensated sum (0 for an empty slice). Exact to rounding for any
/// finite values: the sum is taken on `x · 2^-e` and scaled back.
pub fn mean(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    let scale = Scale::of(x);
    // |mean| ≤ max |x|: scaling back cannot overflow.
    scale.up_unchecked(scaled_mean(x, scale.down()), 1)
}

/// The mean of `x · f` (f a power of two): a compensated sum.
pub(crate) fn scaled_mean(x: &[f64], f: f64) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    neumaier_sum(x, f) / x.len() as f64
}

/// The samples' quantization: every value is `x₀ + k·step` for an integer k (a sensor's LSB, or
/// integer counts), found from the first differences: `step` is the smallest nonzero |Δ|, and
/// every Δ must be a whole multiple of it to [`LATTICE_TOLERANCE`] (the decimals a CSV holds
/// differ from exact multiples by a few ulps of the values).
///
/// Rounding to a step q adds white noise of variance q²/12 when the noise spans a step or more
/// (Widrow's condition, which holds to about 1 % of q²/12 from σ ≳ q/2): at τ₀ it is `share` of
/// the Allan variance σ₁² = ½·mean(Δ²), part of N. Under one step the rounding error follows the
/// signal instead: the short-τ Allan deviation is biased (σ 0.01 under a step of 0.05 reads 40 %
/// low) and no term of the model is the sensor's noise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Lattice {
    /// The step, in the samples' unit.
    pub step: f64,
    /// The Allan deviation at τ₀, √(½·mean(Δ²)), in steps.
    pub noise_steps: f64,
    /// q²/12 over the Allan variance at τ₀: the part of it the rounding makes (when
    /// `noise_steps` ≥ 1).
    pub share: f64,
}

/// How far from a whole number of steps a first difference may be and still be on the lattice.
pub const LATTICE_TOLERANCE: f64 = 1e-6;

/// The lattice the samples sit on, if any ([`Lattice`]); `None` for values off any lattice, a
/// constant series or one with fewer than two values. One pass, stopped at the first
/// difference off the lattice (real-valued noise is found off it within a few samples). A
/// lattice whose one-step differences never occur (values printed to six decimals, say, whose
/// noise spans thousands of steps) is not found: its rounding is negligible.
///
/// ```
/// let x: Vec<f64> = [3, 5, 4, 4, 6, 2].iter().map(|&k| 0.1 + 0.05 * k as f64).collect();
/// let l = gyrokit::series::lattice(&x).unwrap();
/// assert!((l.step - 0.05).abs() < 1e-12);
/// assert!(gyrokit::series::lattice(&[0.1, 0.25, 0.3333]).is_none());
/// ```
pub fn lattice(x: &[f64]) -> Option<Lattice> {
    let step = x
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .filter(|&d| d > 0.0)
        .fold(f64::INFINITY, f64::min);
    if !step.is_finite() {
        return None;
    }
    let mut squares = 0.0;
    for w in x.windows(2) {
        let d = w[1] - w[0];
        let r = d / step;
        if !r.is_finite() || (r - r.round()).abs() > LATTICE_TOLERANCE {
            return None;
        }
        // Δ in steps is a whole number: the sum of its squares is exact.
        squares += r.round() * r.round();
    }
    let allan = (0.5 * squares / (x.len() - 1) as f64).sqrt();
    Some(Lattice {
        step,
        noise_steps: allan,
        share: 1.0 / (12.0 * allan * allan),
    })
}

/// `x` minus its mean.
///
/// # Errors
/// [`Error::InvalidInput`] when `x` is empty or has a value that is not finite, or when a
/// deviation from the mean overflows f64 ("values too large for the deviations from the mean").
pub fn demean(x: &[f64]) -> Result<Vec<f64>> {
    const WHAT: &str = "series::demean";
    check_series(WHAT, "x", x, 1)?;
    let scale = Scale::of(x);
    let f = scale.down();
    let m = scaled_mean(x, f);
    let mut out = try_collect(x.len(), x.iter().map(|v| v * f - m), WHAT, "the result")?;
    scale.up_all(&mut out, 1, WHAT, "the deviations from the mean")?;
    Ok(out)
}

/// `x` minus its least-squares line `a + b·k`.
///
/// ```
/// let r = gyrokit::series::detrend(&[1.0, 3.0, 5.0, 7.0]).unwrap();
/// assert!(r.iter().all(|v| v.abs() < 1e-12));
/// ```
///
/// # Errors
/// [`Error::InvalidInput`] when `x` has fewer than two values or a value that is not finite, or
/// when a residual overflows f64 ("values too large for the residuals").
pub fn detrend(x: &[f64]) -> Result<Vec<f64>> {
    const WHAT: &str = "series::detrend";
    check_series(WHAT, "x", x, 2)?;
    let scale = Scale::of(x);
    let f = scale.down();
    let n = x.len() as f64;
    let centre = (n - 1.0) / 2.0;
    let m = scaled_mean(x, f);
    // With k centred, the slope is Σ (k - c)(x_k - m) / Σ (k - c)², the intercept m.
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (k, v) in x.iter().enumerate() {
        let t = k as f64 - centre;
        sxy += t * (v * f - m);
        sxx += t * t;
    }
    let slope = sxy / sxx;
    let residuals = x
        .iter()
        .enumerate()
        .map(|(k, v)| v * f - m - slope * (k as f64 - centre));
    let mut out = try_collect(x.len(), residuals, WHAT, "the result")?;
    scale.up_all(&mut out, 1, WHAT, "the residuals")?;
    Ok(out)
}

/// A power of two `2^e` that brings a series to unit scale: `max |x| · 2^-e` lies in [0.5, 1)
/// (e clamped to [-1022, 1023], so that `2^-e` is a normal number; `e = 0` for zeros).
/// Multiplying by it is exact, so a computation run on `x · 2^-e` and scaled back gives the
/// result of any scale to rounding, where `x` itself would overflow (a variance of 1e200 values)
/// or underflow.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Scale {
    exponent: i32,
}

impl Scale {
    /// The scale of `max |x|` (non-finite values are ignored).
    pub(crate) fn of(x: &[f64]) -> Scale {
        // Four lanes (a max does not depend on the order).
        let mut lanes = [0.0_f64; 4];
        let mut blocks = x.chunks_exact(4);
        let finite_abs = |v: f64| if v.is_finite() { v.abs() } else { 0.0 };
        for block in &mut blocks {
            for (m, &v) in lanes.iter_mut().zip(block) {
                let a = finite_abs(v);
                if a > *m {
                    *m = a;
                }
            }
        }
        let largest = blocks
            .remainder()
            .iter()
            .fold(lanes.into_iter().fold(0.0, f64::max), |m, &v| {
                m.max(finite_abs(v))
            });
        Scale::of_value(largest)
    }

    /// The scale of one value.
    pub(crate) fn of_value(v: f64) -> Scale {
        if v == 0.0 || !v.is_finite() {
            return Scale { exponent: 0 };
        }
        let biased = ((v.abs().to_bits() >> 52) & 0x7ff) as i32;
        Scale {
            exponent: (biased - 1022).clamp(-1022, 1023),
        }
    }

    /// `e`.
    pub(crate) fn exponent(self) -> i32 {
        self.exponent
    }

    /// `2^-e`: what brings the series to unit scale.
    pub(crate) fn down(self) -> f64 {
        2f64.powi(-self.exponent.clamp(-1022, 1023))
    }

    /// This scale times a factor `c` (finite, non-zero): `(scale', m)` with `2^e · c = 2^e' · m`,
    /// `|m|` in [0.5, 1). A result is then scaled back by `m` (which cannot overflow) and `2^e'`.
    pub(crate) fn times(self, c: f64) -> (Scale, f64) {
        let k = Scale::of_value(c).exponent;
        let m = c * 2f64.powi(-k);
        (
            Scale {
                exponent: self.exponent.saturating_add(k),
            },
            m,
        )
    }

    /// `v · 2^(power·e)`, whatever it is (inf or 0 when beyond f64), by steps of at most 2^1000
    /// (each exact while the value stays normal).
    pub(crate) fn up_unchecked(self, v: f64, power: i32) -> f64 {
        let mut remaining = i64::from(power) * i64::from(self.exponent);
        let mut out = v;
        while remaining != 0 && out != 0.0 && out.is_finite() {
            let step = remaining.clamp(-1000, 1000);
            out *= 2f64.powi(step as i32);
            remaining -= step;
        }
        out
    }

    /// `v · 2^(power·e)` for a quantity of the unit-scale computation that scales as the data to
    /// the `power`: refused when it overflows f64 or falls below its smallest normal number.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] from `what`, naming `quantity`, its order of magnitude and the
    /// limit.
    pub(crate) fn up(self, v: f64, power: i32, what: &'static str, quantity: &str) -> Result<f64> {
        let out = self.up_unchecked(v, power);
        if v == 0.0 || !v.is_finite() || (out.is_finite() && out.abs() >= f64::MIN_POSITIVE) {
            return Ok(out);
        }
        let log10 = v.abs().log10() + f64::from(power) * f64::from(self.exponent) * 2f64.log10();
        let message = if out.is_finite() {
            format!(
                "values too small for {quantity}: it would be about 1e{log10:.0}, \
                 below the smallest normal number 2.2e-308"
            )
        } else {
            format!(
                "values too large for {quantity}: it would be about 1e{log10:.0}, \
                 beyond the largest number 1.8e308"
            )
        };
        Err(Error::InvalidInput { what, message })
    }

    /// [`Scale::up`] on every value (power 1 or 2), in place. Values that are exactly 0 stay 0;
    /// a value that would fall below the smallest normal number becomes a subnormal or 0 (an
    /// element of a series, unlike a statistic, may be that small beside the others).
    ///
    /// # Errors
    /// As [`Scale::up`], for the first value that overflows.
    pub(crate) fn up_all(
        self,
        values: &mut [f64],
        power: i32,
        what: &'static str,
        quantity: &str,
    ) -> Result<()> {
        if self.exponent == 0 {
            return Ok(());
        }
        for (i, v) in values.iter_mut().enumerate() {
            let out = self.up_unchecked(*v, power);
            if !out.is_finite() {
                let quantity = format!("{quantity} (at index {i})");
                return self.up(*v, power, what, &quantity).map(|_| ());
            }
            *v = out;
        }
        Ok(())
    }
}

/// A vector of `n` values from `values`, its memory reserved fallibly.
///
/// # Errors
/// [`Error::InvalidInput`] from `what` naming `quantity` and its size when the memory is not
/// there.
pub(crate) fn try_collect(
    n: usize,
    values: impl Iterator<Item = f64>,
    what: &'static str,
    quantity: &str,
) -> Result<Vec<f64>> {
    let mut out = try_with_capacity(n, what, quantity)?;
    out.extend(values);
    Ok(out)
}

/// An empty vector with room for `n` values, reserved fallibly (running out of memory is an
/// error naming the size, not an abort).
///
/// # Errors
/// [`Error::InvalidInput`] from `what` naming `quantity`, `n` and the bytes asked.
pub(crate) fn try_with_capacity<T>(n: usize, what: &'static str, quantity: &str) -> Result<Vec<T>> {
    let mut out = Vec::new();
    out.try_reserve_exact(n).map_err(|_| Error::InvalidInput {
        what,
        message: format!(
            "not enough memory for {quantity}: {n} values ({:.1e} bytes)",
            n as f64 * std::mem::size_of::<T>() as f64
        ),
    })?;
    Ok(out)
}

/// `n` copies of `value`, reserved fallibly.
///
/// # Errors
/// As [`try_with_capacity`].
pub(crate) fn try_filled<T: Clone>(
    n: usize,
    value: T,
    what: &'static str,
    quantity: &str,
) -> Result<Vec<T>> {
    let mut out = try_with_capacity(n, what, quantity)?;
    out.resize(n, value);
    Ok(out)
}

/// Checks that the series `arg` of the function `what` has at least `min_len` values, all finite.
///
/// # Errors
/// [`Error::InvalidInput`] naming `what` and `arg`, with the length or the first bad index and
/// value.
pub fn check_series(what: &'static str, arg: &str, x: &[f64], min_len: usize) -> Result<()> {
    if x.len() < min_len {
        return Err(Error::InvalidInput {
            what,
            message: format!("{arg} has {} values, at least {min_len} needed", x.len()),
        });
    }
    if let Some((index, value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(Error::InvalidInput {
            what,
            message: format!("{arg} has {value} at index {index}, not a finite number"),
        });
    }
    Ok(())
}

/// Marks a bulk series in a result type: `#[serde(serialize_with = "crate::series::bulk")]` on a
/// `Vec<f64>` field. Natively (JSON) it is a plain sequence; the JS binding (`wasm.rs`, which
/// implements [`Serialize`] for [`Bulk`] on wasm32) hands it over as one `Float64Array`, so that a
/// result carries its long series without a plain JS array per value.
pub struct Bulk<'a>(pub &'a [f64]);

#[cfg(not(target_arch = "wasm32"))]
impl Serialize for Bulk<'_> {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        self.0.serialize(serializer)
    }
}

/// `serialize_with` for a bulk `Vec<f64>` field (see [`Bulk`]).
///
/// # Errors
/// The serializer's.
pub fn bulk<S: serde::Serializer>(
    values: &[f64],
    serializer: S,
) -> std::result::Result<S::Ok, S::Error> {
    Bulk(values).serialize(serializer)
}

/// `serialize_with` for a `Vec<f64>` field whose NaN entries mark values that are undefined:
/// each NaN is written as `null` (JSON has no NaN, and a NaN shown as a number reads as one).
///
/// # Errors
/// The serializer's.
pub fn nan_as_null<S: serde::Serializer>(
    values: &[f64],
    serializer: S,
) -> std::result::Result<S::Ok, S::Error> {
    serializer.collect_seq(values.iter().map(|v| (!v.is_nan()).then_some(*v)))
}

/// `serialize_with` for a field of bulk columns (`Vec<Vec<f64>>`, see [`Bulk`]).
///
/// # Errors
/// The serializer's.
pub fn bulk_columns<S: serde::Serializer>(
    columns: &[Vec<f64>],
    serializer: S,
) -> std::result::Result<S::Ok, S::Error> {
    serializer.collect_seq(columns.iter().map(|c| Bulk(c)))
}

/// Σ a_i b_i over the shorter of the two, in four lanes (which vectorise).
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut lanes = [0.0; 4];
    let (mut a4, mut b4) = (a.chunks_exact(4), b.chunks_exact(4));
    for (u, v) in (&mut a4).zip(&mut b4) {
        for k in 0..4 {
            lanes[k] += u[k] * v[k];
        }
    }
    let tail: f64 = a4
        .remainder()
        .iter()
        .zip(b4.remainder())
        .map(|(u, v)| u * v)
        .sum();
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) + tail
}

/// Σ x·f with Neumaier's compensation: exact to about one rounding for any n. Four interleaved
/// lanes, each compensated without a branch (the select compiles to a blend), run at memory
/// speed; the lanes are then added the same way.
fn neumaier_sum(x: &[f64], f: f64) -> f64 {
    #[inline(always)]
    fn add(sum: &mut f64, compensation: &mut f64, v: f64) {
        let t = *sum + v;
        let big_sum = sum.abs() >= v.abs();
        let (big, small) = if big_sum { (*sum, v) } else { (v, *sum) };
        *compensation += (big - t) + small;
        *sum = t;
    }
    let (mut sums, mut compensations) = ([0.0_f64; 4], [0.0_f64; 4]);
    let mut blocks = x.chunks_exact(4);
    for block in &mut blocks {
        for k in 0..4 {
            add(&mut sums[k], &mut compensations[k], block[k] * f);
        }
    }
    let (mut sum, mut compensation) = (0.0, 0.0);
    for v in sums
        .into_iter()
        .chain(blocks.remainder().iter().map(|v| v * f))
    {
        add(&mut sum, &mut compensation, v);
    }
    sum + (compensation + compensations.iter().sum::<f64>())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// White noise of σ rounded to a step q (written as decimals, as a CSV holds them), on an
    /// offset.
    fn rounded(sigma: f64, q: f64, offset: f64, n: usize, seed: u64) -> Vec<f64> {
        let mut rng = crate::random::Rng::new(seed);
        (0..n)
            .map(|_| {
                let k = (sigma * rng.normal() / q).round();
                format!("{}", offset + k * q).parse().unwrap()
            })
            .collect()
    }

    #[test]
    fn lattice_of_a_rounded_record() {
        // The ADIS16405's case: noise of 6.4 steps of 0.05 °/s, on a bias of 0.4.
        let x = rounded(0.32, 0.05, 0.4, 100_000, 1);
        let l = lattice(&x).expect("on a lattice");
        assert!((l.step / 0.05 - 1.0).abs() < 1e-9, "{l:?}");
        // σ₁² = σ² + q²/12 for the rounded white noise.
        let sigma1 = (0.32f64.powi(2) + 0.05f64.powi(2) / 12.0).sqrt() / 0.05;
        assert!(
            (l.noise_steps / sigma1 - 1.0).abs() < 0.01,
            "{l:?} against {sigma1}"
        );
        assert!((l.share - 1.0 / (12.0 * l.noise_steps.powi(2))).abs() < 1e-15);
        assert!(l.share > 1e-3 && l.share < 3e-3, "{l:?}");
        // Under one step (σ 0.01, step 0.05), and on a large offset.
        let l = lattice(&rounded(0.01, 0.05, 1e6, 100_000, 2)).expect("on a lattice");
        assert!(
            (l.step / 0.05 - 1.0).abs() < 1e-6 && l.noise_steps < 1.0,
            "{l:?}"
        );
    }

    #[test]
    fn no_lattice_for_real_valued_noise_or_a_constant() {
        let mut rng = crate::random::Rng::new(3);
        let x: Vec<f64> = (0..10_000).map(|_| rng.normal()).collect();
        assert_eq!(lattice(&x), None);
        // Noise written to six decimals: its smallest difference is hundreds of steps of 1e-6,
        // so the lattice is not found, nor would its rounding matter.
        let x: Vec<f64> = x
            .iter()
            .map(|v| format!("{v:.6}").parse().unwrap())
            .collect();
        assert!(lattice(&x).is_none_or(|l| l.share < 1e-9));
        assert_eq!(lattice(&[2.0; 10]), None);
        assert_eq!(lattice(&[1.0]), None);
        assert_eq!(lattice(&[-1e308, 1e308, 0.0]), None);
    }

    #[test]
    fn moments_of_a_small_sample() {
        let d = describe(&[2.0, 4.0, 4.0, 5.0, 9.0, 1.0]).unwrap();
        assert_eq!(d.n, 6);
        assert!((d.mean - 25.0 / 6.0).abs() < 1e-15);
        let s2: f64 = [2.0, 4.0, 4.0, 5.0, 9.0, 1.0]
            .iter()
            .map(|v| (v - 25.0 / 6.0_f64).powi(2))
            .sum();
        assert!((d.variance - s2 / 5.0).abs() < 1e-14);
        assert!((d.std - (s2 / 5.0).sqrt()).abs() < 1e-14);
        assert_eq!((d.min, d.max), (1.0, 9.0));
    }

    #[test]
    fn compensated_sum_is_exact_where_a_plain_sum_is_not() {
        // Lanes of 1e100 and -1e100 cancel; the ones survive. A plain sum gives 0 or 1.
        let mut x: Vec<f64> = [1.0, 1e100, 1.0, -1e100].repeat(1001);
        x.extend([1.0, 1e-3, -1.0]);
        assert_eq!(neumaier_sum(&x, 1.0), 2002.001);
    }

    #[test]
    fn large_offset_costs_no_digits() {
        let noise: Vec<f64> = (0..1000)
            .map(|i| ((i * 7919) % 1000) as f64 * 1e-6)
            .collect();
        let shifted: Vec<f64> = noise.iter().map(|v| v + 1e3).collect();
        let a = describe(&noise).unwrap();
        let b = describe(&shifted).unwrap();
        assert!((a.variance - b.variance).abs() / a.variance < 1e-7);
        assert!((b.mean - 1e3 - a.mean).abs() < 1e-12);
    }

    #[test]
    fn constant_series_has_zero_variance_and_nan_shape() {
        let d = describe(&[3.0; 10]).unwrap();
        assert_eq!(d.variance, 0.0);
        assert!(d.skewness.is_none() && d.kurtosis.is_none());
        assert!(d.note.unwrap().contains("constant"));
    }

    #[test]
    fn errors_name_the_problem() {
        let e = describe(&[1.0]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "series::describe: x has 1 values, at least 2 needed"
        );
        let e = describe(&[1.0, f64::NAN, 2.0]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "series::describe: x has NaN at index 1, not a finite number"
        );
        assert!(difference(&[1.0, 2.0], 2).is_err());
    }

    #[test]
    fn demean_and_detrend_remove_level_and_line() {
        let x: Vec<f64> = (0..101)
            .map(|k| 5.0 + 0.25 * k as f64 + ((k * 37) % 11) as f64)
            .collect();
        let d = demean(&x).unwrap();
        assert!(mean(&d).abs() < 1e-13);
        let r = detrend(&x).unwrap();
        assert!(mean(&r).abs() < 1e-12);
        let slope: f64 = r
            .iter()
            .enumerate()
            .map(|(k, v)| (k as f64 - 50.0) * v)
            .sum();
        assert!(slope.abs() < 1e-9);
    }

    #[test]
    fn difference_orders() {
        assert_eq!(difference(&[1.0, 2.0], 0).unwrap(), vec![1.0, 2.0]);
        assert_eq!(difference(&[1.0, 3.0, 6.0], 1).unwrap(), vec![2.0, 3.0]);
    }

    /// Alternating ±1 doubles with every difference: at order 1100, 2^1100 leaves f64 even at
    /// unit scale. Refused naming the order (it came out as NaN, blamed on the next step).
    #[test]
    fn a_difference_that_overflows_names_its_order() {
        let x: Vec<f64> = (0..1200)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let ok = difference(&x, 1000).unwrap();
        assert!(ok.iter().all(|v| v.abs() == 2f64.powi(1000)));
        let e = difference(&x, 1100).unwrap_err().to_string();
        assert!(
            e.starts_with("series::difference: values too large for the difference of order 1100"),
            "{e}"
        );
    }
}

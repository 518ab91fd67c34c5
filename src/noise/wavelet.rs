//! The Haar MODWT wavelet variance, classical and robust, with χ² intervals.
//!
//! Level j (j = 1, 2, …) has the Haar filter of width `L_j = 2^j`, half-width `m = 2^(j−1)`,
//! and τ_j = m Δt. Its coefficients unaffected by the boundary are, for
//! t = 0 … M_j − 1 with `M_j = N − 2m + 1`,
//!
//! `W_{j,t} = (Ȳ_{t+m..t+2m} − Ȳ_{t..t+m}) / 2`,
//!
//! computed as `(x_{t+2m} − 2x_{t+m} + x_t)/(2m)` from the cumulative sum `x` of the centred
//! samples (O(N) per scale). The classical estimate is `ν̂²_j = Σ W²/M_j`; it equals half the
//! overlapping Allan variance at τ = mΔt exactly (the same second differences, the same count).
//! Scales are kept while M_j ≥ 2, the octave grid of `allanDeviation`.
//!
//! **Robust estimate**: first the outlier runs that [`super::outliers`] finds (the MAD of the
//! first differences, 5σ̂) are replaced by the line between their neighbours: a per-scale
//! estimate alone cannot reject an isolated spike at scales wider than about 1/(2ε) samples
//! (ε the outlier rate), where every coefficient contains one (with 1 % of ±50σ spikes on
//! WN + GM, the Huber estimate alone put the GM's σ_b and τc outside 10 %/20 %). At the scales
//! where at least half the windows hold no replaced sample only those are used (a replaced
//! line is smoother than the noise it stands for: it biased the finest scales low beyond their
//! intervals, WN covered in 0/50 seeds); at wider scales all are, less what the lines miss
//! (`ε·Var r/(2m)`, r_k = y_k − (y_{k−1} + y_{k+1})/2; see `keep_clean`). Measured on 50 seeds
//! each with 1 % of ±50σ spikes (`coverage_over_50_seeds`): rejected at 1 % in 0 (was 50) of
//! WN + GM, 4 (50) of WN + 2 GM + RW, 4 (50) of QN + WN + RW + DR. Then, at each scale, the
//! M-estimate of scale of Guerrier et al.: `ν̂²` solves
//! `(1/M) Σ min(W²/ν², c²) = β(c)`, `β(c) = E min(Z², c²)` (Huber's ψ_c, "proposal 2"), which
//! is consistent for centred Gaussian W. c is set by the asymptotic efficiency relative to the
//! classical estimate for independent Gaussian W,
//! `e(c) = 2 (E Z²1{|Z|<c})² / (E min(Z²,c²)² − β²)` (0.6 by default: c ≈ 1.22, β ≈ 0.62; see
//! [`huber_constant`]). The coefficients are not centred under a drift (every one is shifted by
//! `ω m/2`), so the scale is taken about Huber's location μ̂ (same c) and `ν̂² = μ̂² + ŝ`
//! ([`huber_second_moment`]). Each scale ŝ is solved by Newton's method on the concave,
//! piecewise-linear `h(s) = Σ min((W − μ̂)², c² s) − Mβ s`, from `s₀ = Σ(W − μ̂)²/(Mβ)`
//! (to the right of the root, so the iterates decrease monotonically to it). gmwm's own robust estimator uses Tukey's
//! biweight instead (not compared here).
//!
//! **Intervals**: `ν̂² ~ ν² χ²_η/η` with Percival & Walden's equivalent degrees of freedom
//! `η_j = 2ν⁴/Var ν̂²` taken from a spectral density of known shape (their η₂): here a local power
//! law `S ∝ |2 sin πf|^α`, α read from the slope of log ν̂² against log m at the neighbouring
//! scales (`α = −(slope + 1)`, clamped to [−2.4, 2]; the shape alone matters, not the level), and
//! `Var ν̂²` from [`super::covariance`]. η₃ = max(M_j/2^j, 1) (gmwm's `wvar`) is simpler but,
//! for white noise, overstates the degrees of freedom by 4/3 at large scales and far more for a
//! random walk. For the robust estimate η is multiplied by the efficiency (its variance is
//! 1/efficiency times the classical one for independent data; applied to the correlated
//! coefficients as an approximation). The default confidence is 0.95, as gmwm's.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::noise::covariance::Grid;
use crate::noise::outliers::{detect_outliers, OutlierAction, OutlierOptions};
use crate::series::{check_series, try_collect, Scale};
use crate::stats::diagnostics::chi2_quantile;

/// Options of [`wavelet_variance`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", default, deny_unknown_fields)]
pub struct WaveletOptions {
    /// Sample rate, Hz (required).
    pub rate: Option<f64>,
    /// The robust (Huber) M-estimate instead of the mean of squares.
    pub robust: bool,
    /// Confidence of the χ² intervals.
    pub confidence: f64,
    /// Asymptotic efficiency of the robust estimate, in (0.2, 0.99).
    pub efficiency: f64,
}

impl Default for WaveletOptions {
    fn default() -> Self {
        WaveletOptions {
            rate: None,
            robust: false,
            confidence: 0.95,
            efficiency: 0.6,
        }
    }
}

/// The wavelet variance per scale.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct WaveletVariance {
    /// τ_j = 2^(j−1)/rate, s.
    pub tau: Vec<f64>,
    /// ν̂²_j, in u².
    pub wv: Vec<f64>,
    /// Lower end of the χ² interval.
    pub low: Vec<f64>,
    /// Upper end.
    pub high: Vec<f64>,
    /// Whether the robust estimate was used.
    pub robust: bool,
    /// Number of coefficients M_j (not serialised: the binding may expose it).
    #[serde(skip)]
    pub count: Vec<usize>,
    /// Equivalent degrees of freedom η_j.
    #[serde(skip)]
    pub edf: Vec<f64>,
    /// The half-widths m_j = 2^(j−1), samples.
    #[serde(skip)]
    pub m: Vec<usize>,
    /// The sample rate, Hz.
    #[serde(skip)]
    pub rate: f64,
    /// The confidence of `low`…`high`.
    #[serde(skip)]
    pub confidence: f64,
    /// The efficiency of the estimate relative to the classical one (1 when not robust).
    #[serde(skip)]
    pub efficiency: f64,
    /// Robust only: the samples replaced as outliers before the M-estimate.
    #[serde(skip)]
    pub outliers: usize,
}

/// Checks the rate option.
pub(crate) fn check_rate(rate: Option<f64>) -> Result<f64> {
    match rate {
        Some(r) if r > 0.0 && r.is_finite() => Ok(r),
        Some(r) => Err(Error::InvalidOption {
            name: "rate".into(),
            message: format!("the sample rate must be positive (Hz), found {r}"),
        }),
        None => Err(Error::InvalidOption {
            name: "rate".into(),
            message: "the sample rate (Hz) is required".into(),
        }),
    }
}

/// Checks a probability-like option in (lo, hi).
pub(crate) fn check_open(name: &str, value: f64, lo: f64, hi: f64) -> Result<()> {
    if value > lo && value < hi {
        Ok(())
    } else {
        Err(Error::InvalidOption {
            name: name.into(),
            message: format!("expected a value in ({lo}, {hi}), found {value}"),
        })
    }
}

/// The Haar wavelet variance of rate samples `y` (see the module notes).
///
/// ```
/// use gyrokit::noise::{wavelet_variance, WaveletOptions};
/// let mut rng = gyrokit::random::Rng::new(1);
/// let y: Vec<f64> = (0..100_000).map(|_| rng.normal()).collect();
/// let options = WaveletOptions { rate: Some(1.0), ..WaveletOptions::default() };
/// let wv = wavelet_variance(&y, &options)?;
/// // White noise of unit variance: ν² = 1/(2m).
/// assert!((wv.wv[3] * 16.0 - 1.0).abs() < 0.05);
/// assert!(wv.low[3] < wv.wv[3] && wv.wv[3] < wv.high[3]);
/// # Ok::<(), gyrokit::Error>(())
/// ```
///
/// # Errors
/// [`Error::InvalidInput`] for fewer than 4 samples or a non-finite one;
/// [`Error::InvalidOption`] for a missing or non-positive rate, a confidence outside (0, 1) or
/// an efficiency outside (0.2, 0.99).
pub fn wavelet_variance(y: &[f64], options: &WaveletOptions) -> Result<WaveletVariance> {
    let rate = check_rate(options.rate)?;
    check_open("confidence", options.confidence, 0.0, 1.0)?;
    check_open("efficiency", options.efficiency, 0.2, 0.99)?;
    const WHAT: &str = "noise::wavelet_variance";
    check_series(WHAT, "y", y, 4)?;
    // The variances are computed on y · 2^-e (unit scale, exact) and scaled back by 2^2e, so
    // that a record of any scale gives them to rounding, or a refusal where they leave f64.
    let scale = Scale::of(y);
    let scaled;
    let y = if scale.exponent() == 0 {
        y
    } else {
        let f = scale.down();
        scaled = try_collect(y.len(), y.iter().map(|v| v * f), WHAT, "a copy of y")?;
        &scaled[..]
    };
    let mut outliers = 0;
    let cleaned = if options.robust {
        let found = detect_outliers(
            y,
            &OutlierOptions {
                action: OutlierAction::Interpolate,
                ..OutlierOptions::default()
            },
        )?;
        outliers = found.count;
        found.cleaned
    } else {
        None
    };
    // The samples the cleaning replaced, as a running count: a coefficient whose window holds
    // none of them is a clean one.
    let replaced: Option<Vec<u32>> = cleaned.as_deref().map(|c| {
        let mut count = 0u32;
        let mut prefix = Vec::with_capacity(c.len() + 1);
        prefix.push(0);
        for (a, b) in c.iter().zip(y) {
            count += (a != b) as u32;
            prefix.push(count);
        }
        prefix
    });
    // What a replaced sample's line misses of the sample it stands for: about r_k = y_k −
    // (y_{k−1} + y_{k+1})/2, of robust variance Var r; replaced at a rate ε, these misses add
    // a white noise of variance ε·Var r to the windows that hold them (see keep_clean).
    let missed = match &replaced {
        Some(prefix) if n_replaced(prefix) > 0 => {
            let r: Vec<f64> = y.windows(3).map(|w| w[1] - 0.5 * (w[0] + w[2])).collect();
            let (_, s) = crate::noise::outliers::robust_location_scale(&r);
            n_replaced(prefix) as f64 / y.len() as f64 * s * s
        }
        _ => 0.0,
    };
    let x = cumulative(cleaned.as_deref().unwrap_or(y))?;
    let n = y.len();
    let mut result = WaveletVariance {
        tau: Vec::new(),
        wv: Vec::new(),
        low: Vec::new(),
        high: Vec::new(),
        robust: options.robust,
        count: Vec::new(),
        edf: Vec::new(),
        m: Vec::new(),
        rate,
        confidence: options.confidence,
        outliers,
        efficiency: if options.robust {
            options.efficiency
        } else {
            1.0
        },
    };
    let huber = options.robust.then(|| huber_constant(options.efficiency));
    let mut buffer = Vec::new();
    let mut m = 1usize;
    while m <= n / 2 && n - 2 * m + 1 >= 2 {
        let mut count = n - 2 * m + 1;
        let v = match huber {
            None => sum_of_squares(&x, m) / (4.0 * (m as f64).powi(2) * count as f64),
            Some((c, beta)) => {
                coefficients(&x, m, &mut buffer)?;
                let mut all = true;
                if let Some(prefix) = &replaced {
                    all = !keep_clean(&mut buffer, prefix, m);
                    count = buffer.len();
                }
                let v = huber_second_moment(&buffer, c, beta);
                // Windows that hold replaced samples carry their misses: ε·Var r/(2m), the
                // wavelet variance of that white noise, is taken off (never below half).
                if all && missed > 0.0 {
                    (v - missed / (2.0 * m as f64)).max(0.5 * v)
                } else {
                    v
                }
            }
        };
        result.tau.push(m as f64 / rate);
        result.wv.push(v);
        result.count.push(count);
        result.m.push(m);
        m *= 2;
    }
    fill_intervals(&mut result);
    for values in [&mut result.wv, &mut result.low, &mut result.high] {
        for v in values.iter_mut() {
            *v = scale.up(*v, 2, WHAT, "the wavelet variance")?;
        }
    }
    Ok(result)
}

/// Keeps the coefficients whose window (samples t … t + 2m − 1) holds no replaced sample, when
/// at least half of them are such: where outliers are sparse, the line a run was replaced by
/// does not enter the estimate (its smoothness would bias the finest scales low, by about the
/// outlier rate, beyond their tight intervals); where every other window holds one (scales
/// wider than about 1/(4ε)), all are kept, the replaced runs standing for the outliers, and
/// the caller takes off what their lines miss. `prefix[i]` counts the replaced samples before
/// i. Returns whether only the clean ones were kept.
fn keep_clean(coefficients: &mut Vec<f64>, prefix: &[u32], m: usize) -> bool {
    let clean = |t: usize| prefix[t + 2 * m] == prefix[t];
    let kept = (0..coefficients.len()).filter(|&t| clean(t)).count();
    if kept * 2 < coefficients.len() || kept < 2 {
        return false;
    }
    let mut t = 0;
    coefficients.retain(|_| {
        t += 1;
        clean(t - 1)
    });
    true
}

/// The number of replaced samples a running count ends with.
fn n_replaced(prefix: &[u32]) -> u32 {
    prefix.last().copied().unwrap_or(0)
}

/// `x_0 = 0`, `x_{i+1} = x_i + (y_i − ȳ)`.
fn cumulative(y: &[f64]) -> Result<Vec<f64>> {
    let centre = y.iter().sum::<f64>() / y.len() as f64;
    let mut x = Vec::new();
    x.try_reserve_exact(y.len() + 1)
        .map_err(|_| Error::InvalidInput {
            what: "noise::wavelet_variance",
            message: format!("y has {} values, too many to hold twice in memory", y.len()),
        })?;
    x.push(0.0);
    let mut s = 0.0;
    for v in y {
        s += v - centre;
        x.push(s);
    }
    Ok(x)
}

/// `Σ_t (x_{t+2m} − 2x_{t+m} + x_t)²` over t = 0 … L − 2m − 1, in four lanes.
fn sum_of_squares(x: &[f64], m: usize) -> f64 {
    let n = x.len() - 2 * m;
    let (a, b, c) = (&x[..n], &x[m..m + n], &x[2 * m..2 * m + n]);
    let mut lanes = [0.0; 4];
    let mut blocks = 0;
    for ((a4, b4), c4) in a
        .chunks_exact(4)
        .zip(b.chunks_exact(4))
        .zip(c.chunks_exact(4))
    {
        for k in 0..4 {
            let v = c4[k] - 2.0 * b4[k] + a4[k];
            lanes[k] += v * v;
        }
        blocks += 1;
    }
    let tail: f64 = (4 * blocks..n)
        .map(|i| {
            let v = c[i] - 2.0 * b[i] + a[i];
            v * v
        })
        .sum();
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) + tail
}

/// The coefficients `W_t` of half-width m into `out`.
fn coefficients(x: &[f64], m: usize, out: &mut Vec<f64>) -> Result<()> {
    let n = x.len() - 2 * m;
    out.clear();
    out.try_reserve(n).map_err(|_| Error::InvalidInput {
        what: "noise::wavelet_variance",
        message: format!("{n} wavelet coefficients do not fit in memory"),
    })?;
    let scale = 0.5 / m as f64;
    out.extend(
        x[..n]
            .iter()
            .zip(&x[m..m + n])
            .zip(&x[2 * m..2 * m + n])
            .map(|((a, b), c)| (c - 2.0 * b + a) * scale),
    );
    Ok(())
}

/// Φ(z), the standard normal distribution function.
fn normal_cdf(z: f64) -> f64 {
    0.5 * libm::erfc(-z / std::f64::consts::SQRT_2)
}

/// `(β(c), efficiency(c))` of Huber's proposal-2 scale estimate at tuning constant c.
pub fn huber_efficiency(c: f64) -> (f64, f64) {
    let p = 2.0 * normal_cdf(c) - 1.0;
    let q = 1.0 - p;
    let density = (-0.5 * c * c).exp() / (2.0 * std::f64::consts::PI).sqrt();
    let second = p - 2.0 * c * density; // E Z² 1{|Z|<c}
    let fourth = 3.0 * p - 2.0 * c * density * (c * c + 3.0); // E Z⁴ 1{|Z|<c}
    let beta = second + c * c * q;
    let chi_sq = fourth + c.powi(4) * q - beta * beta;
    (beta, 2.0 * second * second / chi_sq)
}

/// The tuning constant c and β(c) for an efficiency in (0.2, 0.99), by bisection.
pub fn huber_constant(efficiency: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (1e-3, 10.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if huber_efficiency(mid).1 < efficiency {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let c = 0.5 * (lo + hi);
    (c, huber_efficiency(c).0)
}

/// The robust second moment `μ̂² + ŝ` of the coefficients: Huber's location μ̂ (ψ_c) and the
/// scale ŝ of `W − μ̂` ([`huber_scale_about`]), solved jointly by alternating (proposal 2).
///
/// The coefficients are not centred where a drift shifts them all by `ω m/2`, nor at the
/// widest scales of a random walk, whose few independent windows share a mean. The scale
/// alone, taken about 0, then reads a constant as spread and clips it: it put the robust
/// wavelet variance of QN + WN + RW + DR 1.5× above the classical one at the widest scale
/// (ln ratio 0.43, 20 seeds without outliers). For centred coefficients μ̂ ≈ 0 and this is
/// the scale alone.
pub fn huber_second_moment(w: &[f64], c: f64, beta: f64) -> f64 {
    let mut s = huber_scale_about(w, 0.0, c, beta, None);
    let mut mu = 0.0;
    for _ in 0..10 {
        let sigma = s.sqrt();
        if !(sigma > 0.0 && sigma.is_finite()) {
            break;
        }
        let before = mu;
        mu = huber_location(w, mu, sigma, c);
        // Centred coefficients (the usual case): the scale about 0 stands, to O(μ²/s) ≤ 1e-6.
        if mu.abs() <= 1e-3 * sigma && before == 0.0 {
            return s;
        }
        s = huber_scale_about(w, mu, c, beta, Some(s));
        if (mu - before).abs() <= 1e-6 * sigma {
            break;
        }
    }
    mu * mu + s
}

/// Huber's location (ψ_c) at the fixed scale σ, by Newton steps on `Σ ψ_c((W − μ)/σ) = 0`
/// for the current clipped set, from `mu`.
fn huber_location(w: &[f64], mut mu: f64, sigma: f64, c: f64) -> f64 {
    for _ in 0..50 {
        let (mut psi, mut inside) = (0.0, 0.0);
        for v in w {
            let r = (v - mu) / sigma;
            if r.abs() < c {
                psi += r;
                inside += 1.0;
            } else {
                psi += c * r.signum();
            }
        }
        if inside == 0.0 {
            break;
        }
        let step = sigma * psi / inside;
        mu += step;
        if step.abs() <= 1e-8 * sigma {
            break;
        }
    }
    mu
}

/// The solution s of `(1/M) Σ min((W − μ)²/s, c²) = β` (Newton from the right; see the module
/// notes), from `start` when it lies right of the root (the previous
/// solution, about a location farther from the centre), else from `Σ(W − μ)²/(Mβ)`.
fn huber_scale_about(w: &[f64], mu: f64, c: f64, beta: f64, start: Option<f64>) -> f64 {
    let n = w.len() as f64;
    let total: f64 = w.iter().map(|v| (v - mu) * (v - mu)).sum();
    if total <= 0.0 {
        return 0.0;
    }
    let c2 = c * c;
    let h = |s: f64| -> f64 {
        w.iter()
            .map(|v| ((v - mu) * (v - mu)).min(c2 * s))
            .sum::<f64>()
            - n * beta * s
    };
    let mut s = match start {
        Some(s) if s > 0.0 && h(s) < 0.0 => s,
        _ => total / (n * beta),
    };
    for _ in 0..100 {
        let limit = c2 * s;
        let mut clipped = 0.0;
        let mut sum = 0.0;
        for v in w {
            let v2 = (v - mu) * (v - mu);
            if v2 > limit {
                clipped += 1.0;
                sum += limit;
            } else {
                sum += v2;
            }
        }
        let h = sum - n * beta * s;
        let slope = c2 * clipped - n * beta;
        if h >= -1e-15 * sum || slope >= 0.0 {
            break;
        }
        let next = s - h / slope;
        if next >= s || next.is_nan() {
            break;
        }
        s = next;
    }
    s
}

/// The local power-law exponent of the spectral density at each scale.
fn local_exponents(m: &[usize], wv: &[f64]) -> Vec<f64> {
    let n = wv.len();
    (0..n)
        .map(|j| {
            let (a, b) = (j.saturating_sub(1), (j + 1).min(n - 1));
            let slope = if a == b || wv[a] <= 0.0 || wv[b] <= 0.0 {
                -1.0
            } else {
                (wv[b] / wv[a]).log2() / ((m[b] as f64) / (m[a] as f64)).log2()
            };
            (-(slope + 1.0)).clamp(-2.4, 2.0)
        })
        .collect()
}

/// η_j for a power-law density of exponent α at each scale (Percival & Walden's η₂).
pub(crate) fn power_law_edf(m: &[usize], count: &[usize], alpha: &[f64]) -> Vec<f64> {
    let mf: Vec<f64> = m.iter().map(|&v| v as f64).collect();
    let cf: Vec<f64> = count.iter().map(|&v| v as f64).collect();
    let grid = Grid::new(&mf, &cf);
    alpha
        .iter()
        .enumerate()
        .map(|(j, &a)| {
            let s: Vec<f64> = grid.s2.iter().map(|&s2| (4.0 * s2).powf(0.5 * a)).collect();
            let v = grid.wv(j, &s);
            let var = grid.variance_at(j, &s);
            (2.0 * v * v / var).max(1.0)
        })
        .collect()
}

/// Fills `edf`, `low` and `high`.
fn fill_intervals(r: &mut WaveletVariance) {
    let alpha = local_exponents(&r.m, &r.wv);
    r.edf = power_law_edf(&r.m, &r.count, &alpha)
        .into_iter()
        .map(|e| (e * r.efficiency).max(1.0))
        .collect();
    let tail = 0.5 * (1.0 - r.confidence);
    r.low.clear();
    r.high.clear();
    for (v, &eta) in r.wv.iter().zip(&r.edf) {
        r.low.push(eta * v / chi2_quantile(1.0 - tail, eta));
        r.high.push(eta * v / chi2_quantile(tail, eta));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The definition: adjacent block means, O(N·m).
    fn naive(y: &[f64], m: usize) -> f64 {
        let count = y.len() - 2 * m + 1;
        let mut sum = 0.0;
        for t in 0..count {
            let a: f64 = y[t..t + m].iter().sum::<f64>() / m as f64;
            let b: f64 = y[t + m..t + 2 * m].iter().sum::<f64>() / m as f64;
            sum += 0.25 * (b - a) * (b - a);
        }
        sum / count as f64
    }

    #[test]
    fn fast_path_equals_the_definition() {
        let mut rng = crate::random::Rng::new(5);
        let mut walk = 0.0;
        let y: Vec<f64> = (0..3001)
            .map(|_| {
                walk += 0.01 * rng.normal();
                rng.normal() + walk + 3.0
            })
            .collect();
        let options = WaveletOptions {
            rate: Some(10.0),
            ..WaveletOptions::default()
        };
        let wv = wavelet_variance(&y, &options).unwrap();
        assert_eq!(wv.m.last().copied(), Some(1024));
        for (&m, v) in wv.m.iter().zip(&wv.wv) {
            let want = naive(&y, m);
            assert!((v - want).abs() <= 1e-10 * want, "m={m}: {v} vs {want}");
        }
    }

    #[test]
    fn huber_constant_has_its_efficiency() {
        let (c, beta) = huber_constant(0.6);
        let (b, e) = huber_efficiency(c);
        assert!((e - 0.6).abs() < 1e-9 && (b - beta).abs() < 1e-12);
        // β(c) by quadrature.
        let h = 1e-4;
        let quad: f64 = (0..100_000)
            .map(|i| {
                let z = (i as f64 + 0.5) * h;
                2.0 * (z * z).min(c * c) * (-0.5 * z * z).exp()
                    / (2.0 * std::f64::consts::PI).sqrt()
                    * h
            })
            .sum();
        assert!((quad - beta).abs() < 1e-6, "{quad} vs {beta}");
        assert!((huber_efficiency(50.0).1 - 1.0).abs() < 1e-9);
    }

    #[test]
    fn robust_estimate_is_consistent_and_resists_outliers() {
        let mut rng = crate::random::Rng::new(8);
        let mut y: Vec<f64> = (0..200_000).map(|_| rng.normal()).collect();
        let options = WaveletOptions {
            rate: Some(1.0),
            robust: true,
            ..WaveletOptions::default()
        };
        let clean = wavelet_variance(&y, &options).unwrap();
        for (j, v) in clean.wv.iter().take(8).enumerate() {
            let want = 0.5 / (1u64 << j) as f64;
            assert!((v / want - 1.0).abs() < 0.05, "j={j}: {v} vs {want}");
        }
        for k in (0..y.len()).step_by(100) {
            y[k] += 50.0;
        }
        let dirty = wavelet_variance(&y, &options).unwrap();
        let classical = wavelet_variance(
            &y,
            &WaveletOptions {
                robust: false,
                ..options.clone()
            },
        )
        .unwrap();
        assert!(
            (dirty.wv[0] / clean.wv[0] - 1.0).abs() < 0.15,
            "{}",
            dirty.wv[0]
        );
        assert!(classical.wv[0] / clean.wv[0] > 5.0);
    }
}

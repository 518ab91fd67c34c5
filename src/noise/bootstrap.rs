//! Parametric-bootstrap intervals for a GMWM fit (`bootstrap: B > 0`): B records of the
//! fitted model's length are simulated from the fitted model ([`super::simulate`], seeds
//! `seed + 1 … seed + B`), their wavelet variance is taken as the data's was (robust or not),
//! the same model is refitted with the same search seed, and each reported quantity's interval
//! is the (1 ∓ confidence)/2 percentile pair of its B values. It costs B times a fit on n
//! samples (≈ 30 ms per 1e6 samples natively); B is limited to [`MAX_REPLICATES`].

use crate::error::{Error, Result};
use crate::noise::gmwm::{estimate, GmwmFit, GmwmOptions, Problem, Spec, TermValues};
use crate::noise::simulate::{simulate, Component};
use crate::noise::terms::TermKind;
use crate::noise::wavelet::{wavelet_variance, WaveletOptions};

/// The most replicates one call runs.
pub const MAX_REPLICATES: u32 = 2000;

fn fields(t: &TermValues) -> [Option<f64>; 11] {
    [
        t.q2,
        t.quantization,
        t.sigma2,
        t.angle_random_walk,
        t.gamma2,
        t.rate_random_walk,
        t.omega,
        t.rate_ramp,
        t.phi,
        t.sigma_b,
        t.tau_c,
    ]
}

fn from_fields(f: [Option<f64>; 11]) -> TermValues {
    TermValues {
        q2: f[0],
        quantization: f[1],
        sigma2: f[2],
        angle_random_walk: f[3],
        gamma2: f[4],
        rate_random_walk: f[5],
        omega: f[6],
        rate_ramp: f[7],
        phi: f[8],
        sigma_b: f[9],
        tau_c: f[10],
    }
}

/// The fitted model as simulator components.
fn components(spec: &Spec, c: &[f64], u: &[f64]) -> Vec<Component> {
    let l = spec.linear.len();
    let mut out: Vec<Component> = spec
        .linear
        .iter()
        .zip(c)
        .map(|(&kind, &v)| match kind {
            TermKind::Qn => Component::Qn { q2: v },
            TermKind::Wn => Component::Wn { sigma2: v },
            TermKind::Rw => Component::Rw { gamma2: v },
            TermKind::Dr | TermKind::Gm => Component::Dr { omega: v.sqrt() },
        })
        .collect();
    for (k, &uk) in u.iter().enumerate() {
        let phi = (-uk.exp()).exp().clamp(1e-300, 1.0 - 1e-16);
        out.push(Component::Gm {
            phi,
            sigma2: c[l + k],
        });
    }
    out
}

/// Replaces the intervals of `fit` by parametric-bootstrap percentiles.
pub(crate) fn intervals(
    fit: &mut GmwmFit,
    spec: &Spec,
    e: &crate::noise::gmwm::Estimate,
    n: usize,
    options: &GmwmOptions,
) -> Result<()> {
    if options.bootstrap > MAX_REPLICATES {
        return Err(Error::InvalidOption {
            name: "bootstrap".into(),
            message: format!(
                "{} replicates asked, at most {MAX_REPLICATES}",
                options.bootstrap
            ),
        });
    }
    let truth = components(spec, &e.c, &e.u);
    let wv_options = WaveletOptions {
        rate: Some(fit.wavelet.rate),
        robust: options.robust,
        confidence: options.confidence,
        efficiency: options.efficiency,
    };
    let dt = 1.0 / fit.wavelet.rate;
    let mut draws: Vec<Vec<[Option<f64>; 11]>> = vec![Vec::new(); fit.terms.len()];
    for b in 0..options.bootstrap {
        let y = simulate(&truth, n, options.seed.wrapping_add(1 + b as u64))?;
        let wv = wavelet_variance(&y, &wv_options)?;
        let p = Problem::new(&wv);
        let eb = estimate(&p, spec, options.seed);
        let values = super::gmwm::point_values(spec, &eb, dt);
        for (d, v) in draws.iter_mut().zip(values) {
            d.push(fields(&v));
        }
    }
    let tail = 0.5 * (1.0 - options.confidence);
    for (term, d) in fit.terms.iter_mut().zip(&draws) {
        let mut low = [None; 11];
        let mut high = [None; 11];
        for f in 0..11 {
            let mut v: Vec<f64> = d
                .iter()
                .filter_map(|x| x[f])
                .filter(|x| x.is_finite())
                .collect();
            if v.is_empty() {
                continue;
            }
            v.sort_by(f64::total_cmp);
            let at = |q: f64| v[((q * (v.len() - 1) as f64).round() as usize).min(v.len() - 1)];
            low[f] = Some(at(tail));
            high[f] = Some(at(1.0 - tail));
        }
        term.low = from_fields(low);
        term.high = from_fields(high);
    }
    Ok(())
}

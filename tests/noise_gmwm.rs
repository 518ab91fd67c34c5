//! GMWM on simulated composites and real records (issue 18, points 1–7).

use gyrokit::allan::{allan_deviation, AllanOptions};
use gyrokit::noise::simulate::{simulate, Component};
use gyrokit::noise::{
    fit_gmwm, wavelet_variance, GmwmFit, GmwmOptions, ModelChoice, TermKind, WaveletOptions,
};

fn options(rate: f64, model: &[TermKind]) -> GmwmOptions {
    GmwmOptions {
        rate: Some(rate),
        model: ModelChoice::Terms(model.to_vec()),
        ..GmwmOptions::default()
    }
}

fn show(fit: &GmwmFit) {
    for t in &fit.terms {
        println!(
            "  {:?} {:?}\n     low {:?}\n     high {:?}",
            t.kind, t.value, t.low, t.high
        );
    }
    println!("  gof {:?} objective {}", fit.gof, fit.objective);
}

#[test]
fn explore() {
    use TermKind::*;
    let truth = [
        Component::Wn { sigma2: 1.0 },
        Component::Gm {
            phi: 0.999,
            sigma2: 1e-3,
        },
    ];
    for seed in 0..3 {
        let y = simulate(&truth, 1_000_000, seed).unwrap();
        let t = std::time::Instant::now();
        let fit = fit_gmwm(&y, &options(100.0, &[Wn, Gm])).unwrap();
        println!("seed {seed} {:?}", t.elapsed());
        show(&fit);
    }
}

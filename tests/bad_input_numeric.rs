//! Regression tests for the numeric part of issue 16 (report bad-input-2026-12-16): each
//! hostile input gives a clear `Error` or a correct answer, never a panic, a hang or NaN/∞.

use gyrokit::arma::select::select_order;
use gyrokit::arma::simulate::simulate_arma;
use gyrokit::arma::{fit, ArmaModel, ArmaSpec, Method as ArmaMethod};
use gyrokit::error::Error;
use gyrokit::kalman::{filter, Method};

fn paper_series(n: usize) -> Vec<f64> {
    let model = ArmaModel {
        ar: vec![-0.5671, -0.2613, -0.0697],
        ma: vec![-0.9963],
        sigma2: 5.812,
    };
    simulate_arma(&model, n, 1).unwrap()
}

fn option_name(e: &Error) -> String {
    match e {
        Error::InvalidOption { name, .. } => name.clone(),
        other => panic!("expected an option error, got {other:?}"),
    }
}

/// Bug 3 (P28): MLE start values with long-AR order 1 < p panicked in Hannan–Rissanen.
#[test]
fn mle_with_short_long_ar_order_does_not_panic() {
    let x = paper_series(5000);
    for m in 0..=2 {
        let spec = ArmaSpec {
            long_ar_order: Some(m),
            ..ArmaSpec::new(3, 1)
        };
        let f = fit(&x, &spec).unwrap();
        assert!(f.log_likelihood.is_finite());
    }
}

/// Bug 6 (cases 545, 574, 565, 576): orders and grids are bounded.
#[test]
fn orders_and_grids_are_bounded() {
    let x = paper_series(2000);
    let e = fit(&x, &ArmaSpec::new(20, 10)).unwrap_err();
    assert_eq!(option_name(&e), "p");
    assert!(e.to_string().contains("limit 12"), "{e}");
    let e = fit(&x, &ArmaSpec::new(4_294_967_295, 0)).unwrap_err();
    assert_eq!(option_name(&e), "p");
    let e = fit(&x, &ArmaSpec::new(1, 13)).unwrap_err();
    assert_eq!(option_name(&e), "q");
    let spec = ArmaSpec {
        method: ArmaMethod::HannanRissanen,
        long_ar_order: Some(usize::MAX),
        ..ArmaSpec::new(1, 1)
    };
    assert_eq!(option_name(&fit(&x, &spec).unwrap_err()), "long_ar_order");
    let template = ArmaSpec::new(0, 0);
    let e = select_order(&x, 20, 10, &template).unwrap_err();
    assert_eq!(option_name(&e), "max_p");
    let e = select_order(&x, 10, 10, &template).unwrap_err();
    assert!(e.to_string().contains("121 cells"), "{e}");
    let e = select_order(&x, 1_000_000, 0, &template).unwrap_err();
    assert_eq!(option_name(&e), "max_p");
}

/// Bug 16 (cases 631, 633): the adaptive filter refuses ρ ≥ 1.
#[test]
fn adaptive_filter_refuses_rho_at_or_above_one() {
    let model = ArmaModel {
        ar: vec![0.5],
        ma: vec![0.3],
        sigma2: 1.0,
    };
    let z = simulate_arma(&model, 1000, 2).unwrap();
    for rho in [1.0, 1.5, f64::INFINITY, f64::NAN, 0.0, -0.5] {
        let e = filter(&z, &model, Method::Adaptive { rho }, 1.0).unwrap_err();
        assert_eq!(option_name(&e), "rho", "rho = {rho}");
    }
    assert!(filter(&z, &model, Method::Adaptive { rho: 0.7 }, 1.0).is_ok());
}

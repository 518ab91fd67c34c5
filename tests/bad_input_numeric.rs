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

/// Bug 7 (case 793, P64, P65): an overflowing range no longer hangs the chart code, and
/// absurd sizes are refused.
#[test]
fn charts_survive_overflowing_ranges_and_refuse_absurd_sizes() {
    use gyrokit::plot::{correlogram_svg, lines_svg, ChartOptions, LineData};
    let options = ChartOptions::default();
    let huge = [
        LineData {
            name: "y".into(),
            x: vec![0.0, 1.0],
            y: vec![-1.7e308, 1.7e308],
        },
        LineData {
            name: "x".into(),
            x: vec![-f64::MAX, f64::MAX],
            y: vec![0.0, 1.0],
        },
    ];
    for line in &huge {
        let svg = lines_svg(std::slice::from_ref(line), &options).unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..40.min(svg.len())]);
    }
    correlogram_svg(&[1.0, -1.7e308, 1.7e308], &[0.0, 0.1, 0.1], &options).unwrap();
    let line = &huge[..1];
    for (width, height) in [
        (Some(4_000_000_000), None),
        (Some(0), None),
        (None, Some(20_000)),
    ] {
        let options = ChartOptions {
            width,
            height,
            ..ChartOptions::default()
        };
        let e = lines_svg(line, &options).unwrap_err();
        assert!(matches!(e, Error::InvalidOption { .. }), "{e:?}");
    }
}

/// Bug 4 (cases 714, 715): deviations scaled by 1e±200 made nalgebra's SVD panic; now refused
/// with "values too large or too small".
#[test]
fn noise_model_fit_refuses_deviations_it_cannot_square() {
    use gyrokit::allan::noise_model::{fit_noise_model, FitMethod};
    use gyrokit::allan::simulate::{simulate_gyro, GyroNoise};
    use gyrokit::allan::terms::Terms;
    use gyrokit::allan::{allan_deviation, AllanOptions};
    let noise = GyroNoise {
        angle_random_walk: 0.05,
        ..GyroNoise::default()
    };
    let y = simulate_gyro(100.0, 20_000, 1, &noise).unwrap();
    let curve = allan_deviation(&y, &AllanOptions::new(100.0)).unwrap();
    assert!(fit_noise_model(&curve, FitMethod::Weighted, Terms::splat(true)).is_ok());
    for factor in [1e200, 1e-200, 1e100] {
        let mut scaled = curve.clone();
        scaled.dev.iter_mut().for_each(|d| *d *= factor);
        let e = fit_noise_model(&scaled, FitMethod::Weighted, Terms::splat(true)).unwrap_err();
        assert!(e.to_string().contains("too large or too small"), "{e}");
    }
}

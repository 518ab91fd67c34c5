//! The native core's hot paths under criterion: CSV parsing, the exact ARMA fit, the Kalman
//! filters, the Allan deviation and the noise-model fit, on seeded inputs.
use criterion::{black_box, criterion_group, criterion_main, Criterion};

use gyrokit::allan::noise_model::{fit_noise_model, FitMethod};
use gyrokit::allan::terms::Terms;
use gyrokit::allan::{allan_deviation, AllanOptions};
use gyrokit::arma::{self, simulate::simulate_arma, ArmaModel, ArmaSpec};
use gyrokit::io::csv::{parse_csv, CsvOptions};
use gyrokit::kalman::{self, Method};

fn paper() -> ArmaModel {
    ArmaModel {
        ar: vec![-0.5671, -0.2613, -0.0697],
        ma: vec![-0.9963],
        sigma2: 5.812,
    }
}

fn core(c: &mut Criterion) {
    let x = simulate_arma(&paper(), 100_000, 7).unwrap();
    let mut text = String::from("t,gx,gy,gz\n");
    for (k, v) in x.iter().enumerate() {
        text.push_str(&format!(
            "{:.2},{v:.9},{:.9},{:.9}\n",
            k as f64 / 100.0,
            v * 0.5,
            -v
        ));
    }
    let bytes = text.into_bytes();
    let mut group = c.benchmark_group("core");
    group.sample_size(10);
    group.bench_function("csv 1e5 rows x 4", |b| {
        b.iter(|| parse_csv(black_box(&bytes), CsvOptions::default()).unwrap())
    });
    let fit_data = &x[..10_000];
    group.bench_function("mle arma(3,1) 1e4", |b| {
        b.iter(|| arma::fit(black_box(fit_data), &ArmaSpec::new(3, 1)).unwrap())
    });
    let z: Vec<f64> = x
        .iter()
        .enumerate()
        .map(|(k, v)| v + ((k * 7919) % 13) as f64 * 0.1)
        .collect();
    for (name, method) in [
        ("exact", Method::Exact),
        ("colored", Method::Colored),
        ("adapt.", Method::Adaptive { rho: 0.5 }),
    ] {
        group.bench_function(format!("kalman {name} 1e5"), |b| {
            b.iter(|| kalman::filter(black_box(&z), &paper(), method, 2.0).unwrap())
        });
    }
    let plain = AllanOptions {
        confidence: None,
        ..AllanOptions::new(100.0)
    };
    group.bench_function("oadev octave 1e5", |b| {
        b.iter(|| allan_deviation(black_box(&x), &plain).unwrap())
    });
    let curve = allan_deviation(&x, &AllanOptions::new(100.0)).unwrap();
    group.bench_function("oadev+ci+fit 1e5", |b| {
        b.iter(|| {
            let curve = allan_deviation(black_box(&x), &AllanOptions::new(100.0)).unwrap();
            fit_noise_model(&curve, FitMethod::Weighted, Terms::splat(true)).unwrap()
        })
    });
    group.bench_function("fit alone 1e5", |b| {
        b.iter(|| fit_noise_model(black_box(&curve), FitMethod::Weighted, Terms::splat(true)).unwrap())
    });
    group.finish();
}

criterion_group!(benches, core);
criterion_main!(benches);

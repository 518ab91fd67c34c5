//! Speed of the Kalman filters on the criterion bench's input (the paper's ARMA(3, 1), 1e5
//! steps, R = 2), and of the guarded adaptive filter where its loop check shrinks the weights on
//! nearly every step (ARMA(1, 1) with θ = -0.999, 2e4 steps, R by the paper's rule: the
//! bisection of the check runs at each of them), robust to a shared machine: each filter runs
//! ROUNDS times (default 30, interleaved) and the minimum and the median of the wall times are
//! printed, in ms, with the adaptive filters' repair counts; ONLY keeps the workloads whose name
//! starts with it (for a profiler):
//!
//!     cargo run --release --manifest-path benches/native/Cargo.toml --bin kalman_speed -- [ROUNDS [ONLY]]

use std::time::Instant;

use gyrokit::arma::{simulate::simulate_arma, ArmaModel};
use gyrokit::kalman::{self, FilterOutput, Method};
use gyrokit::random::Rng;

/// A named workload: the measurements, the model, the method and R.
type Workload = (&'static str, Vec<f64>, ArmaModel, Method, f64);

fn main() {
    let rounds: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(30);
    let paper = ArmaModel {
        ar: vec![-0.5671, -0.2613, -0.0697],
        ma: vec![-0.9963],
        sigma2: 5.812,
    };
    let x = simulate_arma(&paper, 100_000, 7).unwrap();
    let z: Vec<f64> = (x.iter().enumerate())
        .map(|(k, v)| v + ((k * 7919) % 13) as f64 * 0.1)
        .collect();
    let shrinking = ArmaModel {
        ar: vec![0.18],
        ma: vec![-0.999],
        sigma2: 0.118,
    };
    let x = simulate_arma(&shrinking, 20_000, 17).unwrap();
    let mut rng = Rng::new(18);
    let zs: Vec<f64> = x
        .iter()
        .map(|v| v + 0.002f64.sqrt() * rng.normal())
        .collect();
    let rs = kalman::paper_measurement_noise(&zs, 0.1);
    let adaptive = Method::Adaptive { rho: 0.5 };
    let only = std::env::args().nth(2).unwrap_or_default();
    let mut workloads: Vec<Workload> = vec![
        ("exact", z.clone(), paper.clone(), Method::Exact, 2.0),
        ("colored", z.clone(), paper.clone(), Method::Colored, 2.0),
        ("adaptive", z, paper, adaptive, 2.0),
        ("loop-shrinking adaptive (2e4)", zs, shrinking, adaptive, rs),
    ];
    workloads.retain(|w| w.0.starts_with(&only));
    let run = |(_, z, model, method, r): &Workload| -> FilterOutput {
        kalman::filter(std::hint::black_box(z), model, *method, *r).unwrap()
    };
    let mut times = vec![Vec::new(); workloads.len()];
    for _ in 0..rounds {
        for (i, workload) in workloads.iter().enumerate() {
            let start = Instant::now();
            let out = run(workload);
            times[i].push(start.elapsed().as_secs_f64() * 1e3);
            std::hint::black_box(out);
        }
    }
    for (workload, t) in workloads.iter().zip(&mut times) {
        t.sort_by(f64::total_cmp);
        let name = workload.0;
        println!(
            "{name:>30}: min {:8.3} ms  median {:8.3} ms",
            t[0],
            t[t.len() / 2]
        );
        if matches!(workload.3, Method::Adaptive { .. }) {
            let out = run(workload);
            println!(
                "{:>30}  repairs: q clipped {:?}, p clipped {:?}, p floored {:?}, s floored {:?}, loop shrunk {:?}",
                "",
                out.q_clipped,
                out.p_clipped,
                out.p_floored,
                out.s_floored,
                out.loop_shrunk
            );
        }
    }
}

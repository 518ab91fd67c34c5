//! A cheap test for the guarded adaptive filter's loop check ([`super::companion::loop_scale`]):
//! whether the closed loop `A` of the state prediction has spectral radius within a bound, from
//! its characteristic polynomial and the Schur–Cohn test instead of an eigenproblem, leaving to
//! the eigenvalues only the radii it cannot tell from the bound (see below), so that every
//! decision, and γ, is the eigenvalues' (the tests below check it bit for bit).
//!
//! `A = [[Φ - b₀ H, b₁ … b_{q-1}], [-H, 0], [0, shift]]` of size `n = d + q - 1`, with Φ the
//! companion matrix of φ (first row φ₁…φ_d, ones below the diagonal), `b₀ = Φ K + γ w₁` and
//! `b_j = γ w_{j+1}` (K the gain, `w_j = u^{(j)}/S` the noise projection's weights). `A` is the
//! open loop `[[Φ, b₁…], [0, shift]]` (determinant `z^{q-1} a(z)`, `a(z) = det(zI - Φ) =
//! z^d - Σ φ_i z^{d-i}`) plus the rank-one feedback `-[b₀; 1; 0] e₁ᵀ`, so by the matrix
//! determinant lemma
//!
//! `χ(z) = det(zI - A) = z^{q-1} a(z) + Σ_{i=0}^{q-1} z^{q-1-i} N_{b_i}(z)`,
//!
//! where `N_v(z) = a(z) · H (zI - Φ)⁻¹ v` has the coefficient `v₀` at `z^{d-1}` and
//! `Σ_{m=1}^{d-t} v_m φ_{m+t}` at `z^{d-1-t}`, t = 1…d-1 (solve `(zI - Φ) y = v` from the
//! bottom: `y_i = (y_{i-1} + v_i)/z`). With `c_k` the coefficient of `z^{n-k}` (c₀ = 1), all
//! roots lie in the open disc of radius r iff the monic `χ(rζ)/rⁿ`, coefficients `c_k/r^k`,
//! passes the Schur–Cohn (Levinson step-down) test: with `κ_m = c_m` (the constant term; in the
//! code `c_m/c_0`, as rounding leaves `c_0` near 1),
//! `|κ_m| < 1` and `c'_i = (c_i - κ_m c_{m-i})/(1 - κ_m²)`, i < m, recursively to degree 0.
//!
//! The step-down carries a first-order bound on the rounding error of every coefficient (from
//! the sizes of the terms summed into χ, then through each step, whose division by `1 - κ²`
//! amplifies it): a step decides only when `|κ|` is below 1, or at least 1, by more than its
//! error bound, and else the test is left undecided. (Near a repeated root close to the circle
//! `|κ|` comes within about δ² of 1 while its error grows as ε/δ: a plain step-down there calls
//! a stable polynomial unstable.)
//!
//! The test is run at `r = bound·(1 ∓ δ)`, δ = [`MARGIN`]: stable inside the smaller disc proves
//! the radius is within the bound, unstable outside the larger proves it exceeds it, and a radius
//! in between (or a non-finite coefficient, or a step too close to call) is left to the
//! eigenvalues. The decision is then the eigenvalues' wherever they are accurate to δ: simple
//! roots to about ε‖A‖, but a root repeated m times only to about ε^{1/m} (measured here for a
//! defective triple root in the tests below: 1.7e-5), hence δ = 1e-4; the band costs
//! eigenvalues only at the bisection's last steps and for radii in (0.9998, 1.0).

use super::companion;

/// The relative width of the band around the bound that the test leaves to the eigenvalues.
pub(super) const MARGIN: f64 = 1e-4;

/// Whether the spectral radius of `A` (as above) is within `bound`: `Some(true)`/`Some(false)`
/// when the Schur–Cohn test decides it with [`MARGIN`] to spare, `None` when it lies within the
/// margin of the bound. `phi_row` is Φ's first row (length d), `phi_k` is `Φ K`, `weights` the
/// `w_j` one after the other (q ≥ 1 of length d each), `gamma` their factor; `scratch` is reused.
pub(super) fn within(
    phi_row: &[f64],
    phi_k: &[f64],
    weights: &[f64],
    gamma: f64,
    bound: f64,
    scratch: &mut Scratch,
) -> Option<bool> {
    if phi_row.is_empty() || weights.len() % phi_row.len() != 0 || weights.is_empty() {
        return None;
    }
    characteristic(phi_row, phi_k, weights, gamma, scratch);
    let finite = |v: &Vec<f64>| v.iter().all(|c| c.is_finite());
    if !(finite(&scratch.chi) && finite(&scratch.size)) {
        return None;
    }
    if schur_stable(bound * (1.0 - MARGIN), scratch)? {
        return Some(true);
    }
    if !schur_stable(bound * (1.0 + MARGIN), scratch)? {
        return Some(false);
    }
    None
}

/// [`companion::loop_scale`]'s γ with each decision taken by [`within`] at `bound`, and
/// by `by_eigenvalues` (whether the eigenvalue radius at γ is within the bound) only where
/// [`within`] leaves it: the same γ as the eigenvalues alone whenever the two agree outside the
/// margin. Arguments as for [`within`], with the DC gain's limit on γ
/// ([`companion::dc_limit`]); no weights (q = 0) give 1.
pub(super) fn loop_scale(
    phi_row: &[f64],
    phi_k: &[f64],
    weights: &[f64],
    (bound, dc_limit): (f64, f64),
    scratch: &mut Scratch,
    mut by_eigenvalues: impl FnMut(f64) -> bool,
) -> f64 {
    if weights.is_empty() {
        return 1.0;
    }
    companion::loop_scale_by(dc_limit, |gamma| {
        within(phi_row, phi_k, weights, gamma, bound, scratch)
            .unwrap_or_else(|| by_eigenvalues(gamma))
    })
}

/// Buffers for [`within`], kept across steps so that it allocates nothing.
#[derive(Debug, Default)]
pub(super) struct Scratch {
    /// χ's coefficients.
    chi: Vec<f64>,
    /// The sum of the magnitudes of the terms of each coefficient.
    size: Vec<f64>,
    /// The step-down's coefficients and their error bounds.
    work: Vec<f64>,
    error: Vec<f64>,
}

/// The coefficients `c_0…c_n` of `χ(z) = det(zI - A)` (`c_k` at `z^{n-k}`, c₀ = 1) in
/// `scratch.chi`, and in `scratch.size` the sum of the magnitudes of the terms of each (with
/// `|Φ K|` and `γ|w|` for the entries of `b₀`).
fn characteristic(
    phi_row: &[f64],
    phi_k: &[f64],
    weights: &[f64],
    gamma: f64,
    scratch: &mut Scratch,
) {
    let (chi, size) = (&mut scratch.chi, &mut scratch.size);
    let d = phi_row.len();
    let q = weights.len() / d;
    chi.clear();
    chi.resize(d + q, 0.0);
    size.clear();
    size.resize(d + q, 0.0);
    // z^{q-1} a(z): c_k = -φ_k, k = 1…d.
    chi[0] = 1.0;
    size[0] = 1.0;
    for k in 1..=d {
        chi[k] = -phi_row[k - 1];
        size[k] = phi_row[k - 1].abs();
    }
    // z^{q-1-i} N_{b_i}(z): the coefficient of z^{d-1-t} in N lands in c_{1+i+t}.
    for (i, w) in weights.chunks_exact(d).enumerate() {
        let b = |m: usize| -> (f64, f64) {
            let v = gamma * w[m];
            if i == 0 {
                (phi_k[m] + v, phi_k[m].abs() + v.abs())
            } else {
                (v, v.abs())
            }
        };
        let (b0, b0_size) = b(0);
        chi[1 + i] += b0;
        size[1 + i] += b0_size;
        for t in 1..d {
            let (mut n_t, mut n_size) = (0.0, 0.0);
            for m in 1..=d - t {
                let (bm, bm_size) = b(m);
                n_t += bm * phi_row[m + t - 1];
                n_size += bm_size * phi_row[m + t - 1].abs();
            }
            chi[1 + i + t] += n_t;
            size[1 + i + t] += n_size;
        }
    }
}

/// Whether every root of the monic polynomial `scratch.chi` (`c_k` at `z^{n-k}`) lies in the
/// open disc of radius `r`: the Schur–Cohn step-down on `c_k / r^k`, with a first-order bound on
/// each coefficient's rounding error (from `scratch.size`); `None` when a step's `|κ|` is within
/// its error bound of 1.
fn schur_stable(r: f64, scratch: &mut Scratch) -> Option<bool> {
    let Scratch {
        chi,
        size,
        work,
        error,
    } = scratch;
    let n = chi.len();
    // Each c_k sums at most q·d + 1 ≤ (n/2)² + 1 terms (n = d + q here), each with at most two
    // roundings (b₀'s sum, the product): (n²/4 + 3) ε of their magnitude, doubled for safety.
    let unit = f64::EPSILON * (n * n / 2 + 6) as f64;
    work.clear();
    error.clear();
    let mut scale = 1.0;
    for (&ck, &sk) in chi.iter().zip(size.iter()) {
        work.push(ck * scale);
        error.push(unit * sk * scale);
        scale /= r;
    }
    let eps = f64::EPSILON;
    for m in (1..n).rev() {
        // κ = c_m / c_0 (c_0 is 1 up to rounding).
        let lead = work[0];
        let kappa = work[m] / lead;
        let kappa_error = (error[m] + kappa.abs() * error[0]) / lead.abs() + eps * kappa.abs();
        if !(kappa.is_finite() && kappa_error.is_finite()) {
            return None;
        }
        if kappa.abs() - kappa_error >= 1.0 {
            return Some(false);
        }
        if kappa.abs() + kappa_error >= 1.0 {
            return None;
        }
        let norm = 1.0 - kappa * kappa;
        let norm_error = 2.0 * kappa.abs() * kappa_error + eps;
        if norm_error >= 0.5 * norm {
            return None;
        }
        // c'_i = (c_i - κ c_{m-i}) / (1 - κ²), i = 0…m-1, in pairs (i, m - i).
        for i in 0..=m / 2 {
            let j = m - i;
            let (low, high) = (work[i], work[j]);
            let (low_error, high_error) = (error[i], error[j]);
            let new_low = (low - kappa * high) / norm;
            let new_high = (high - kappa * low) / norm;
            let step_error = |a: f64, a_error: f64, b: f64, b_error: f64, new: f64| {
                let num_error = a_error
                    + kappa.abs() * b_error
                    + kappa_error * b.abs()
                    + eps * (a.abs() + (kappa * b).abs());
                (num_error + new.abs() * norm_error) / norm * (1.0 + 4.0 * eps) + eps * new.abs()
            };
            error[i] = step_error(low, low_error, high, high_error, new_low);
            error[j] = step_error(high, high_error, low, low_error, new_high);
            work[i] = new_low;
            work[j] = new_high;
        }
    }
    Some(true)
}

#[cfg(test)]
mod tests {
    use super::companion::LOOP_BOUND;
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// `A` built entry by entry as [`super::super::companion`]'s loop check builds it.
    fn closed_loop(
        phi_row: &[f64],
        phi_k: &[f64],
        weights: &[Vec<f64>],
        gamma: f64,
    ) -> DMatrix<f64> {
        let d = phi_row.len();
        let q = weights.len();
        let n = d + q - 1;
        let mut a = DMatrix::<f64>::zeros(n, n);
        for j in 0..d {
            a[(0, j)] = phi_row[j];
        }
        for i in 1..d {
            a[(i, i - 1)] = 1.0;
        }
        for i in 0..d {
            a[(i, 0)] -= phi_k[i] + gamma * weights[0][i];
        }
        for (j, w) in weights.iter().enumerate().skip(1) {
            for i in 0..d {
                a[(i, d + j - 1)] = gamma * w[i];
            }
        }
        if q > 1 {
            a[(d, 0)] = -1.0;
            for j in 1..q - 1 {
                a[(d + j, d + j - 1)] = 1.0;
            }
        }
        a
    }

    /// χ equals det(zI - A) at n + 1 points, and the test agrees with the eigenvalues wherever
    /// they are away from the bound, for random systems of every d ≤ 5, q ≤ 4.
    #[test]
    fn the_polynomial_and_the_test_agree_with_the_eigenvalues() {
        let mut rng = crate::random::Rng::new(11);
        let mut decided = [0usize; 2];
        for case in 0..4000 {
            let d = 1 + case % 5;
            let q = 1 + (case / 5) % 4;
            let spread = [0.3, 1.0, 2.0][case % 3];
            let mut draw =
                |len: usize| -> Vec<f64> { (0..len).map(|_| spread * rng.normal()).collect() };
            let (phi_row, phi_k) = (draw(d), draw(d));
            let weights: Vec<Vec<f64>> = (0..q).map(|_| draw(d)).collect();
            let gamma = 0.7;
            let a = closed_loop(&phi_row, &phi_k, &weights, gamma);
            let slices: Vec<f64> = weights.concat();
            let mut scratch = Scratch::default();
            characteristic(&phi_row, &phi_k, &slices, gamma, &mut scratch);
            let chi = &scratch.chi;
            let n = a.nrows();
            for z in [-1.3, -0.4, 0.2, 0.9, 1.7, 2.5] {
                let det = (DMatrix::identity(n, n) * z - &a).determinant();
                let poly = chi.iter().fold(0.0, |acc, c| acc * z + c);
                let size = chi.iter().map(|c| c.abs()).sum::<f64>() * 2.5f64.powi(n as i32);
                assert!(
                    (det - poly).abs() <= 1e-11 * size,
                    "case {case}: {det} vs {poly}"
                );
            }
            let radius = a
                .complex_eigenvalues()
                .iter()
                .map(|c| c.norm())
                .fold(0.0, f64::max);
            // Bounds around the radius, near and far, on both sides.
            for bound in [radius * 0.5, radius * 0.999, radius * 1.001, radius * 2.0] {
                let mut scratch = Scratch::default();
                let verdict = within(&phi_row, &phi_k, &slices, gamma, bound, &mut scratch);
                assert_eq!(
                    verdict,
                    Some(radius <= bound),
                    "case {case}: radius {radius}, bound {bound}"
                );
                decided[usize::from(radius <= bound)] += 1;
            }
        }
        assert!(decided[0] > 1000 && decided[1] > 1000, "{decided:?}");
    }

    /// A radius within the margin of the bound is left to the eigenvalues.
    #[test]
    fn a_radius_at_the_bound_is_undecided() {
        // d = 1, q = 1: A = [φ₁ - Φ K - γ w₁], one eigenvalue.
        let mut scratch = Scratch::default();
        let verdict = within(&[0.5], &[0.1], &[-0.5999], 1.0, 0.9999, &mut scratch);
        assert_eq!(verdict, None);
        let verdict = within(&[0.5], &[0.1], &[-0.59], 1.0, 0.9999, &mut scratch);
        assert_eq!(verdict, Some(true));
        let verdict = within(&[0.5], &[0.1], &[-0.61], 1.0, 0.9999, &mut scratch);
        assert_eq!(verdict, Some(false));
        let verdict = within(&[0.5], &[0.1], &[f64::NAN], 1.0, 0.9999, &mut scratch);
        assert_eq!(verdict, None);
    }

    /// A random system of loop_scale's inputs: Φ (companion of `phi_row`), K and the weights.
    struct Loop {
        phi_row: Vec<f64>,
        phi: DMatrix<f64>,
        gain: DVector<f64>,
        weights: Vec<DVector<f64>>,
    }

    impl Loop {
        fn new(phi_row: Vec<f64>, gain: DVector<f64>, weights: Vec<DVector<f64>>) -> Self {
            let d = phi_row.len();
            let phi = DMatrix::from_fn(d, d, |i, j| match i {
                0 => phi_row[j],
                _ if j + 1 == i => 1.0,
                _ => 0.0,
            });
            Loop {
                phi_row,
                phi,
                gain,
                weights,
            }
        }

        fn random(rng: &mut crate::random::Rng, d: usize, q: usize, spread: f64) -> Self {
            let mut draw =
                |len: usize| -> Vec<f64> { (0..len).map(|_| spread * rng.normal()).collect() };
            let phi_row = draw(d);
            let gain = DVector::from_vec(draw(d));
            let weights = (0..q).map(|_| DVector::from_vec(draw(d))).collect();
            Loop::new(phi_row, gain, weights)
        }

        fn radius(&self, gamma: f64) -> f64 {
            companion::closed_loop_radius(&self.phi, &self.gain, &self.weights, gamma)
        }

        /// The system whose `A` at every γ has the characteristic roots of this one times `c`
        /// (`φ_i c^i`, `(ΦK)_m c^{1-m}`, `w_{i,m} c^{1+i-m}`, 0-based m and i), so that its radius
        /// is `c` times this one's; `None` if its Φ is singular.
        fn scaled(&self, c: f64) -> Option<Self> {
            let phi_row: Vec<f64> = (self.phi_row.iter().enumerate())
                .map(|(i, p)| p * c.powi(i as i32 + 1))
                .collect();
            let power = |e: i32| c.powi(e);
            let phi_k = &self.phi * &self.gain;
            let phi_k = DVector::from_fn(phi_k.len(), |m, _| phi_k[m] * power(1 - m as i32));
            let weights = (self.weights.iter().enumerate())
                .map(|(i, w)| {
                    DVector::from_fn(w.len(), |m, _| w[m] * power(1 + i as i32 - m as i32))
                })
                .collect();
            let mut out = Loop::new(phi_row, DVector::zeros(self.gain.len()), weights);
            out.gain = out.phi.clone().lu().solve(&phi_k)?;
            Some(out)
        }

        /// This system scaled so that its radius at `gamma` is `target` (to rounding).
        fn at(&self, gamma: f64, target: f64) -> Option<Self> {
            let radius = self.radius(gamma);
            (radius > 1e-3)
                .then(|| self.scaled(target / radius))
                .flatten()
        }

        fn flat(&self) -> Vec<f64> {
            self.weights
                .iter()
                .flat_map(|w| w.iter().copied())
                .collect()
        }

        /// [`loop_scale`] as the filter runs it, with how many γ were left to the eigenvalues.
        fn fast_scale(&self) -> (f64, usize) {
            let phi_k = &self.phi * &self.gain;
            let mut scratch = Scratch::default();
            let mut left = 0;
            let gamma = loop_scale(
                &self.phi_row,
                phi_k.as_slice(),
                &self.flat(),
                (LOOP_BOUND, f64::INFINITY),
                &mut scratch,
                |g| {
                    left += 1;
                    self.radius(g) <= LOOP_BOUND
                },
            );
            (gamma, left)
        }
    }

    /// Systems with a double (d = 2) or triple (d = 3) defective root `rho` at γ = 1 (K = 0, q = 1),
    /// where the eigenvalues are least accurate (their error is about ε^{1/2} and ε^{1/3}).
    fn repeated_root(d: usize, rho: f64, phi_row: &[f64]) -> Loop {
        let b = match d {
            2 => vec![phi_row[0] - 2.0 * rho, 1.0 + rho * rho / phi_row[1]],
            _ => {
                let b1 = 1.0 - rho.powi(3) / phi_row[2];
                vec![
                    phi_row[0] - 3.0 * rho,
                    b1,
                    (3.0 * rho * rho + phi_row[1] - b1 * phi_row[1]) / phi_row[2],
                ]
            }
        };
        Loop::new(
            phi_row.to_vec(),
            DVector::zeros(d),
            vec![DVector::from_vec(b)],
        )
    }

    /// The random systems of the two tests below: for every d, q = 1…4, 600 seeded draws as they
    /// are, and each scaled so that its radius equals the loop bound (or lies 1e-12…1e-6 off it)
    /// at γ = 1 or at a random γ; then the repeated roots at and around the bound.
    fn systems() -> Vec<Loop> {
        let mut rng = crate::random::Rng::new(2026);
        let mut all = Vec::new();
        for d in 1..=4 {
            for q in 1..=4 {
                for case in 0..600 {
                    let spread = [0.2, 0.5, 1.0, 2.0][case % 4];
                    let base = Loop::random(&mut rng, d, q, spread);
                    let offset = [0.0, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6, -1e-6][case % 7];
                    let gamma = if case % 2 == 0 { 1.0 } else { rng.uniform() };
                    if let Some(at) = base.at(gamma, LOOP_BOUND * (1.0 + offset)) {
                        all.push(at);
                    }
                    all.push(base);
                }
            }
        }
        for d in [2, 3] {
            for k in 0..200 {
                let phi_row: Vec<f64> = (0..d).map(|_| 0.2 + rng.uniform()).collect();
                let offset = [
                    0.0, 1e-12, -1e-12, 1e-9, -1e-9, 3e-8, -3e-8, 1e-6, -1e-6, 1e-5, -1e-5,
                ][k % 11];
                all.push(repeated_root(d, LOOP_BOUND * (1.0 + offset), &phi_row));
            }
        }
        all
    }

    /// Every decision `within` takes agrees with the eigenvalue radius of `companion`'s loop
    /// check, at bounds far from, near and exactly at the radius, on the systems above at
    /// γ = 1, 0 and a random γ; it leaves only radii near the bound to the eigenvalues.
    #[test]
    fn within_agrees_with_the_eigenvalue_radius() {
        let mut rng = crate::random::Rng::new(5);
        let (mut decided, mut left, mut left_far) = ([0usize; 2], 0usize, 0usize);
        let mut scratch = Scratch::default();
        for (case, sys) in systems().iter().enumerate() {
            let phi_k = &sys.phi * &sys.gain;
            let flat = sys.flat();
            for gamma in [1.0, 0.0, rng.uniform()] {
                let radius = sys.radius(gamma);
                let factors = [
                    0.5,
                    1.0 - 1e-4,
                    1.0 - 1e-6,
                    1.0 - 1e-12,
                    1.0,
                    1.0 + 1e-12,
                    1.0 + 1e-6,
                    1.0 + 1e-4,
                    2.0,
                ];
                // Relative bounds around radii of the loop bound's order only: a radius near 0
                // (the lags' zero roots, repeated) is one the eigenvalues place only to ε^{1/q}.
                let near = (0.25..=4.0).contains(&radius);
                let bounds =
                    (factors.iter().filter(|_| near).map(|f| radius * f)).chain([LOOP_BOUND]);
                for bound in bounds {
                    match within(
                        &sys.phi_row,
                        phi_k.as_slice(),
                        &flat,
                        gamma,
                        bound,
                        &mut scratch,
                    ) {
                        Some(verdict) => {
                            assert_eq!(
                                verdict,
                                radius <= bound,
                                "case {case}, γ {gamma}: radius {radius:e}, bound {bound:e}"
                            );
                            decided[usize::from(verdict)] += 1;
                        }
                        None => {
                            left += 1;
                            left_far += usize::from((radius / bound - 1.0).abs() > 2.0 * MARGIN);
                        }
                    }
                }
            }
        }
        eprintln!(
            "decided (out, within) {decided:?}, left to the eigenvalues {left} ({left_far} far)"
        );
        assert!(decided[0] > 50_000 && decided[1] > 50_000, "{decided:?}");
        assert_eq!(
            left_far, 0,
            "radii more than twice the margin off the bound left to the eigenvalues"
        );
    }

    /// `loop_scale` with the fast test gives bit for bit the γ of `companion::loop_scale` (the
    /// eigenvalues alone) on the systems above, in all three outcomes (1, 0, bisected).
    #[test]
    fn loop_scale_is_bitwise_the_eigenvalue_one() {
        let (mut outcomes, mut left, mut bisected_calls) = ([0usize; 3], 0usize, 0usize);
        for (case, sys) in systems().iter().enumerate() {
            let by_eigenvalues =
                companion::loop_scale(&sys.phi, &sys.gain, &sys.weights, LOOP_BOUND, f64::INFINITY);
            let (fast, calls) = sys.fast_scale();
            assert_eq!(
                fast.to_bits(),
                by_eigenvalues.to_bits(),
                "case {case}: γ {fast} with the test, {by_eigenvalues} by the eigenvalues"
            );
            let outcome = match fast {
                1.0 => 0,
                0.0 => 1,
                _ => 2,
            };
            outcomes[outcome] += 1;
            left += calls;
            if outcome == 2 {
                bisected_calls += 32;
            }
        }
        eprintln!("outcomes (1, 0, bisected) {outcomes:?}; eigenvalue calls {left} (without the test: at least {bisected_calls} for the bisected alone)");
        assert!(outcomes.iter().all(|&n| n > 500), "{outcomes:?}");
    }
}

//! The five terms of the IEEE noise model (Std 952 for gyros, Std 1293 for accelerometers), as
//! one generic type: a fit holds `Terms<Option<Coefficient>>`, a conversion
//! `Terms<Option<Converted>>`, a simulation `Terms<f64>`.
//!
//! The Allan variance of a rate record in unit u is
//! `σ²(τ) = 3Q²/τ² + N²/τ + (2 ln2/π) B² + K²τ/3 + R²τ²/2`, each coefficient an amount of u times
//! `s^p`: Q in u·s (p = 1), N in u·√s (½), B in u (0), K in u/√s (−½), R in u/s (−1).
//! A gyro's u is an angular rate (the terms: quantization, angle random walk, bias instability,
//! rate random walk, rate ramp); an accelerometer's u is an acceleration, and the same five
//! terms are velocity quantization, velocity random walk, bias instability, acceleration random
//! walk and acceleration ramp. One type, two unit systems ([`Sensor`]).

use std::ops::{Index, IndexMut};

use serde::{Deserialize, Serialize};

/// One of the five terms (serde names as the JS API's keys).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Term {
    /// Q: quantization (white angle noise).
    Quantization,
    /// N: angle random walk (white rate noise).
    AngleRandomWalk,
    /// B: bias instability (flicker rate noise).
    BiasInstability,
    /// K: rate random walk.
    RateRandomWalk,
    /// R: rate ramp.
    RateRamp,
}

/// Which kind of sensor the rate samples come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sensor {
    /// A gyroscope: angular rate.
    #[default]
    Gyro,
    /// An accelerometer: specific force.
    Accel,
}

impl Term {
    /// Q, N, B, K, R in the model's order.
    pub const ALL: [Term; 5] = [
        Term::Quantization,
        Term::AngleRandomWalk,
        Term::BiasInstability,
        Term::RateRandomWalk,
        Term::RateRamp,
    ];

    /// The position in [`Term::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// Its key in the JS API, e.g. `angleRandomWalk`.
    pub fn key(self) -> &'static str {
        [
            "quantization",
            "angleRandomWalk",
            "biasInstability",
            "rateRandomWalk",
            "rateRamp",
        ][self.index()]
    }

    /// The Rust field of [`Terms`] that holds it, e.g. `angle_random_walk`.
    pub fn field(self) -> &'static str {
        [
            "quantization",
            "angle_random_walk",
            "bias_instability",
            "rate_random_walk",
            "rate_ramp",
        ][self.index()]
    }

    /// The letter of IEEE Std 952: Q, N, B, K or R.
    pub fn symbol(self) -> &'static str {
        ["Q", "N", "B", "K", "R"][self.index()]
    }

    /// The power p of seconds in the coefficient's unit (u·s^p, u the rate unit).
    pub fn time_power(self) -> f64 {
        [1.0, 0.5, 0.0, -0.5, -1.0][self.index()]
    }

    /// The term's name for `sensor`, e.g. "angle random walk" or "velocity random walk".
    pub fn name(self, sensor: Sensor) -> &'static str {
        const GYRO: [&str; 5] = [
            "quantization",
            "angle random walk",
            "bias instability",
            "rate random walk",
            "rate ramp",
        ];
        const ACCEL: [&str; 5] = [
            "velocity quantization",
            "velocity random walk",
            "bias instability",
            "acceleration random walk",
            "acceleration ramp",
        ];
        match sensor {
            Sensor::Gyro => GYRO[self.index()],
            Sensor::Accel => ACCEL[self.index()],
        }
    }
}

/// A value per term.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Terms<T> {
    /// Q.
    pub quantization: T,
    /// N.
    pub angle_random_walk: T,
    /// B.
    pub bias_instability: T,
    /// K.
    pub rate_random_walk: T,
    /// R.
    pub rate_ramp: T,
}

impl<T> Terms<T> {
    /// The value `f(term)` for each term.
    pub fn from_fn(mut f: impl FnMut(Term) -> T) -> Self {
        Terms {
            quantization: f(Term::Quantization),
            angle_random_walk: f(Term::AngleRandomWalk),
            bias_instability: f(Term::BiasInstability),
            rate_random_walk: f(Term::RateRandomWalk),
            rate_ramp: f(Term::RateRamp),
        }
    }

    /// The values in the order Q, N, B, K, R.
    pub fn into_array(self) -> [T; 5] {
        [
            self.quantization,
            self.angle_random_walk,
            self.bias_instability,
            self.rate_random_walk,
            self.rate_ramp,
        ]
    }

    /// From values in the order Q, N, B, K, R.
    pub fn from_array([q, n, b, k, r]: [T; 5]) -> Self {
        Terms {
            quantization: q,
            angle_random_walk: n,
            bias_instability: b,
            rate_random_walk: k,
            rate_ramp: r,
        }
    }

    /// `f(term, value)` for each term.
    pub fn map<U>(self, mut f: impl FnMut(Term, T) -> U) -> Terms<U> {
        let [q, n, b, k, r] = self.into_array();
        Terms::from_array([
            f(Term::Quantization, q),
            f(Term::AngleRandomWalk, n),
            f(Term::BiasInstability, b),
            f(Term::RateRandomWalk, k),
            f(Term::RateRamp, r),
        ])
    }

    /// The pairs of values, term by term.
    pub fn zip<U>(self, other: Terms<U>) -> Terms<(T, U)> {
        let [a0, a1, a2, a3, a4] = self.into_array();
        let [b0, b1, b2, b3, b4] = other.into_array();
        Terms::from_array([(a0, b0), (a1, b1), (a2, b2), (a3, b3), (a4, b4)])
    }

    /// The references to the values.
    pub fn as_ref(&self) -> Terms<&T> {
        Terms {
            quantization: &self.quantization,
            angle_random_walk: &self.angle_random_walk,
            bias_instability: &self.bias_instability,
            rate_random_walk: &self.rate_random_walk,
            rate_ramp: &self.rate_ramp,
        }
    }

    /// (term, value) in the order Q, N, B, K, R.
    pub fn iter(&self) -> impl Iterator<Item = (Term, &T)> {
        Term::ALL.into_iter().zip(self.as_ref().into_array())
    }
}

impl<T: Clone> Terms<T> {
    /// The same value for every term.
    pub fn splat(value: T) -> Self {
        Terms::from_fn(|_| value.clone())
    }
}

impl<T> Index<Term> for Terms<T> {
    type Output = T;
    fn index(&self, term: Term) -> &T {
        match term {
            Term::Quantization => &self.quantization,
            Term::AngleRandomWalk => &self.angle_random_walk,
            Term::BiasInstability => &self.bias_instability,
            Term::RateRandomWalk => &self.rate_random_walk,
            Term::RateRamp => &self.rate_ramp,
        }
    }
}

impl<T> IndexMut<Term> for Terms<T> {
    fn index_mut(&mut self, term: Term) -> &mut T {
        match term {
            Term::Quantization => &mut self.quantization,
            Term::AngleRandomWalk => &mut self.angle_random_walk,
            Term::BiasInstability => &mut self.bias_instability,
            Term::RateRandomWalk => &mut self.rate_random_walk,
            Term::RateRamp => &mut self.rate_ramp,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terms_keep_their_order_and_names() {
        let t = Terms::from_fn(|term| term.index());
        assert_eq!(t.into_array(), [0, 1, 2, 3, 4]);
        assert_eq!(t[Term::RateRandomWalk], 3);
        let doubled = t.map(|_, v| 2 * v);
        assert_eq!(doubled.zip(t).rate_ramp, (8, 4));
        let symbols: String = t.iter().map(|(term, _)| term.symbol()).collect();
        assert_eq!(symbols, "QNBKR");
        assert_eq!(
            Term::AngleRandomWalk.name(Sensor::Accel),
            "velocity random walk"
        );
        let json = serde_json::to_string(&Terms::from_fn(|t| t.index())).unwrap();
        assert_eq!(
            json,
            r#"{"quantization":0,"angleRandomWalk":1,"biasInstability":2,"rateRandomWalk":3,"rateRamp":4}"#
        );
    }
}

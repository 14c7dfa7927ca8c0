//! The fusion policy: how one window's per-sensor estimates become the fused rate.
//!
//! One piece of code for the stand's MCU ([`StreamingFusion::update`](crate::StreamingFusion))
//! and the host's per-window pipeline (`ratefuse_sim::pipeline::Pipeline::run`), so that what
//! the host study validates is what the stand runs. Per window:
//!
//! 1. **pilot**: `omega_p`, the fusion of the gyro and the encoder alone, each with its budget
//!    ([`Policy::pilot`]); the centripetal rate is estimated at it (its sign and the rate at
//!    which its variance is taken);
//! 2. **candidates** ([`Policy::candidates`]): each sensor's rate and random variance with its
//!    systematic budget ([`Budgets`], evaluated by the formulas of [`crate::budget`]: the
//!    encoder's at its own rate over the encoder window's duration, the tangential one over
//!    the time integrated); the centripetal rate only when **informative**: not flagged
//!    uninformative by its estimator and `Var(omega_c) + s_c(|omega_p|) < omega_p^2 / 9` (a
//!    total error below a third of the rate);
//! 3. **fusion** ([`Policy::fuse`]): inverse-variance weights `1 / (v_k + s_k(omega))` at the
//!    fused rate ([`fuse`], a fixed number of re-weighting passes).
//!
//! The random-only fusion (the study's `ml_fusion_random`) is the same policy with
//! [`Budgets::none`] ([`Policy::random_only`]). The per-sensor variances come from the
//! estimators, which apply their own small-window rule ([`crate::estimate::SMALL_WINDOW`]) and,
//! for the encoder, the count law ([`crate::Encoder::with_counting`]) or, without it, the
//! count-quantisation floor ([`crate::Encoder::with_count_information`]).

use crate::Real;
use crate::budget::Budgets;
use crate::error::Error;
use crate::estimate::Estimate;
use crate::fusion::{Candidate, fuse};
use crate::per_sensor::PerSensor;

/// What one sensor offers a window's fusion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Offer<T> {
    /// Its rate, rad/s.
    pub rate: T,
    /// The variance of its random error, (rad/s)^2.
    pub variance: T,
    /// Its estimator judged the window uninformative (the centripetal sensor near rest:
    /// [`Flags::uninformative`](crate::Flags)).
    pub uninformative: bool,
    /// For an integrated rate (the tangential sensor): seconds integrated since its known
    /// start; 0 otherwise.
    pub elapsed: T,
}

impl<T: Real> Offer<T> {
    /// A rate with its random variance.
    pub fn new(rate: T, variance: T) -> Self {
        Self { rate, variance, uninformative: false, elapsed: T::zero() }
    }

    /// An estimator's rate, variance and its `uninformative` flag.
    pub fn of(e: &Estimate<T>) -> Self {
        Self { uninformative: e.flags.uninformative, ..Self::new(e.value, e.variance) }
    }

    /// An integrated rate (the tangential sensor's) after `elapsed` seconds.
    pub fn integrated(rate: T, variance: T, elapsed: T) -> Self {
        Self { elapsed, ..Self::new(rate, variance) }
    }
}

/// One window's offers: `None` for a sensor that has nothing this window.
pub type Offers<T> = PerSensor<Option<Offer<T>>>;

/// The candidates of a window's fusion, with their budgets (`None`: not offered, or gated out).
pub type Candidates<T> = PerSensor<Option<Candidate<T>>>;

/// The fused rate of a window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fusion<T> {
    /// Fused rate, rad/s.
    pub rate: T,
    /// Its variance `1 / sum p_k`, (rad/s)^2.
    pub variance: T,
    /// Normalised weights; 0 for a sensor not used.
    pub weights: PerSensor<T>,
    /// Sensors used.
    pub used: usize,
    /// Consistency statistic `sum p_k (omega_k - omega)^2`.
    pub chi2: T,
}

/// The duration of a window of `n` samples whose first and last are `span` seconds apart:
/// `n` sample intervals, `span n / (n - 1)` (0 for fewer than two samples). The encoder
/// budget's window length, on the MCU and on the host.
pub fn window_duration<T: Real>(span: T, n: usize) -> T {
    if n < 2 { T::zero() } else { span * T::count(n) / T::count(n - 1) }
}

/// The fusion policy: the systematic budgets, and the rules above.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Policy<T> {
    /// The systematic budgets the candidates carry.
    pub budgets: Budgets<T>,
}

impl<T: Real> Policy<T> {
    /// The policy with these budgets.
    pub fn new(budgets: Budgets<T>) -> Self {
        Self { budgets }
    }

    /// The policy weighted by the random variances alone ([`Budgets::none`]).
    pub fn random_only() -> Self {
        Self::new(Budgets::none())
    }

    /// The gyro's candidate: its offer with its budget.
    pub fn gyro(&self, offer: Option<Offer<T>>) -> Option<Candidate<T>> {
        offer.and_then(|o| Candidate::new(o.rate, o.variance, self.budgets.gyro).ok())
    }

    /// The encoder's candidate: its offer with its budget at its own rate over a window of
    /// `window` seconds (see [`window_duration`]).
    pub fn encoder(&self, offer: Option<Offer<T>>, window: T) -> Option<Candidate<T>> {
        offer.and_then(|o| {
            let sys = self.budgets.encoder.systematic(o.rate, window);
            Candidate::new(o.rate, o.variance, sys).ok()
        })
    }

    /// The centripetal accelerometer's candidate, with no gate (the gate is
    /// [`informative`](Self::informative)).
    pub fn centripetal(&self, offer: Option<Offer<T>>) -> Option<Candidate<T>> {
        offer.and_then(|o| Candidate::new(o.rate, o.variance, self.budgets.centripetal).ok())
    }

    /// The tangential integrated rate's candidate, with the budget of its integration time.
    pub fn tangential(&self, offer: Option<Offer<T>>) -> Option<Candidate<T>> {
        offer.and_then(|o| {
            let sys = self.budgets.tangential.systematic(o.elapsed);
            Candidate::new(o.rate, o.variance, sys).ok()
        })
    }

    /// The pilot: the fusion of the gyro and the encoder alone (`None` when neither offers a
    /// usable rate).
    pub fn pilot(&self, offers: &Offers<T>, window: T) -> Option<T> {
        let cands = [self.gyro(offers.gyro), self.encoder(offers.encoder, window)];
        fuse(&cands).ok().map(|f| f.rate).filter(|r| r.finite())
    }

    /// Whether a centripetal offer is informative at the pilot: not flagged uninformative and
    /// `Var(omega_c) + s_c(|omega_p|) < omega_p^2 / 9` (at its own rate without a pilot).
    pub fn informative(&self, offer: &Offer<T>, pilot: Option<T>) -> bool {
        let p = pilot.unwrap_or(offer.rate).abs();
        !offer.uninformative
            && offer.variance + self.budgets.centripetal.variance_at(p) < p * p / T::cst(9.0)
    }

    /// The window's candidates: gyro, encoder and tangential with their budgets, the
    /// centripetal one when [`informative`](Self::informative) at `pilot`.
    pub fn candidates(&self, offers: &Offers<T>, pilot: Option<T>, window: T) -> Candidates<T> {
        let cen = offers.centripetal.filter(|o| self.informative(o, pilot));
        PerSensor {
            gyro: self.gyro(offers.gyro),
            encoder: self.encoder(offers.encoder, window),
            centripetal: self.centripetal(cen),
            tangential: self.tangential(offers.tangential),
        }
    }

    /// The fusion of the candidates.
    ///
    /// # Errors
    /// As [`fuse`]: `Degenerate` when no candidate is usable or the result is not
    /// representable.
    pub fn fuse(&self, cands: &Candidates<T>) -> Result<Fusion<T>, Error> {
        let f = fuse(&cands.into_array())?;
        Ok(Fusion {
            rate: f.rate,
            variance: f.variance,
            weights: PerSensor::from_array(f.weights),
            used: f.used,
            chi2: f.chi2,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::budget::{EncoderBudget, Systematic, TangentialBudget};

    fn budgets() -> Budgets<f64> {
        Budgets {
            gyro: Systematic::new(1e-6, 2e-5).unwrap(),
            encoder: EncoderBudget::new(&[(core::f64::consts::TAU, 2.4e-6)]).unwrap(),
            centripetal: Systematic::with_inv_rate(0.0, 1e-5, 4e-4).unwrap(),
            tangential: TangentialBudget { alpha_bias: 1e-4, scale: 1e-5 },
        }
    }

    #[test]
    fn the_gate_sets_aside_a_centripetal_rate_near_rest() {
        let p = Policy::new(budgets());
        let offers = Offers {
            gyro: Some(Offer::new(0.01, 1e-10)),
            encoder: Some(Offer::new(0.01, 1e-12)),
            centripetal: Some(Offer::new(0.0101, 1e-8)),
            tangential: None,
        };
        let pilot = p.pilot(&offers, 1.0);
        // at 0.01 rad/s the bias term alone is (4e-4 / 0.01)^2 = 1.6e-3 > 1e-4 / 9
        let c = p.candidates(&offers, pilot, 1.0);
        assert!(c.gyro.is_some() && c.encoder.is_some() && c.centripetal.is_none());
        // with no budgets the same offer passes
        let r = Policy::random_only().candidates(&offers, pilot, 1.0);
        assert!(r.centripetal.is_some());
        let f = p.fuse(&c).unwrap();
        assert_eq!(f.used, 2);
        assert!((f.weights.gyro + f.weights.encoder - 1.0).abs() < 1e-12);
        assert_eq!(f.weights.centripetal, 0.0);
    }

    #[test]
    fn candidates_carry_the_budget_formulas() {
        let b = budgets();
        let p = Policy::new(b);
        let offers = Offers {
            gyro: Some(Offer::new(2.0, 1e-10)),
            encoder: Some(Offer::new(2.0, 1e-12)),
            centripetal: Some(Offer::new(2.0, 1e-9)),
            tangential: Some(Offer::integrated(2.0, 1e-8, 3.0)),
        };
        let c = p.candidates(&offers, Some(2.0), 0.5);
        assert_eq!(c.gyro.unwrap().systematic, b.gyro);
        assert_eq!(c.encoder.unwrap().systematic, b.encoder.systematic(2.0, 0.5));
        assert_eq!(c.centripetal.unwrap().systematic, b.centripetal);
        assert_eq!(c.tangential.unwrap().systematic, b.tangential.systematic(3.0));
        assert_eq!(window_duration(0.999_f64, 1000), 0.999 * 1000.0 / 999.0);
        assert_eq!(window_duration(1.0_f64, 1), 0.0);
    }
}

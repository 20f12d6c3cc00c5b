//! Linear Bellman combination (da Silva, Durand & Popovic 2009; Todorov 2009):
//!
//! ```text
//! alpha_i = softmax_i( log w_i - v_i(x, k) / lambda ),   u = clamp( sum_i alpha_i clamp(u_i(x, k)) )
//! ```
//! A tick is fixed-size mat-vecs over the bank: no allocation, no error path.

use ilqr::{ControlBounds, Dynamics};
use nalgebra::SVector;

use crate::error::{invalid, Error};
use crate::policy::PolicyTable;

/// Largest bank a controller blends without allocating (its scratch lives on the stack).
pub const MAX_POLICIES: usize = 16;

/// Default temperature lambda for throw banks (in the throw cost's units, where the
/// costs-to-go are ~1-4). Chosen from the measured regimes, see `docs/blending.md`.
pub const DEFAULT_TEMPERATURE: f64 = 1e4;

/// Check blend weights: finite, `>= 0`, not all zero (else an error naming `weights`).
pub fn check_blend_weights(weights: &[f64]) -> Result<(), Error> {
    if weights.iter().any(|w| !w.is_finite()) {
        return Err(Error::NonFinite { name: "weights" });
    }
    if weights.iter().any(|&w| w < 0.0) {
        return invalid("weights", "must be >= 0");
    }
    if !weights.iter().any(|&w| w > 0.0) {
        return invalid("weights", "must not all be zero");
    }
    Ok(())
}

/// Check that there is one weight per policy of a bank of `n`, then [`check_blend_weights`].
pub fn check_bank_weights(weights: &[f64], n: usize) -> Result<(), Error> {
    if weights.len() != n {
        return invalid("weights", format!("must have shape ({n},), got ({},)", weights.len()));
    }
    check_blend_weights(weights)
}

/// The model of a bank: `given`, else the model the first item was planned for; every item
/// that says what it was planned for must name that model. Errors: no model at all
/// ([`Error::MissingModel`]), an item planned for another ([`Error::ModelMismatch`]).
pub fn bank_model<M: PartialEq + Clone>(given: Option<&M>, planned_for: &[Option<M>]) -> Result<M, Error> {
    let model = match (given, planned_for.first()) {
        (Some(m), _) => m.clone(),
        (None, Some(Some(m))) => m.clone(),
        _ => return Err(Error::MissingModel),
    };
    match planned_for.iter().position(|m| m.as_ref().is_some_and(|m| *m != model)) {
        Some(index) => Err(Error::ModelMismatch { index }),
        None => Ok(model),
    }
}

/// Write `alpha_i = w_i exp(-v_i / lambda) / sum_j w_j exp(-v_j / lambda)` into `alphas`,
/// as a log-sum-exp over the weights' support `S = {i : w_i > 0}`:
///
/// ```text
/// l_i = ln w_i - v_i / lambda  (i in S),   alpha_i = exp(l_i - max_S l) / sum_S exp(l_j - max_S l)
/// ```
/// so `alpha_i = 0` off the support and the alphas sum to 1 for any values. Limits: a value
/// of `-inf` (or a `v / lambda` overflowing to it) takes the whole mass, shared by weight among
/// such policies; `+inf` or NaN values get 0 unless every supported value is, in which case the
/// alphas are the weights normalised; `lambda = inf` gives the weights normalised.
/// Errors (no fallback): weights non-finite, negative or all zero.
pub fn blend_weights(values: &[f64], weights: &[f64], temperature: f64, alphas: &mut [f64]) -> Result<(), Error> {
    let n = values.len();
    debug_assert!(weights.len() == n && alphas.len() == n);
    check_blend_weights(weights)?;
    let scaled = |i: usize| -> f64 {
        if temperature.is_infinite() {
            return 0.0;
        }
        let s = values[i] / temperature;
        if s.is_nan() { f64::INFINITY } else { s }
    };
    // Policies whose scaled value is -inf dominate every finite one: blend only those.
    let dominant = (0..n).any(|i| weights[i] > 0.0 && scaled(i) == f64::NEG_INFINITY);
    let all_worst = (0..n).all(|i| weights[i] == 0.0 || scaled(i) == f64::INFINITY);
    let mut max_logit = f64::NEG_INFINITY;
    for i in 0..n {
        let s = scaled(i);
        alphas[i] = if weights[i] == 0.0 {
            f64::NEG_INFINITY
        } else if dominant {
            if s == f64::NEG_INFINITY { weights[i].ln() } else { f64::NEG_INFINITY }
        } else if all_worst {
            weights[i].ln()
        } else {
            weights[i].ln() - s
        };
        max_logit = max_logit.max(alphas[i]);
    }
    let mut sum = 0.0;
    for a in alphas.iter_mut() {
        *a = (*a - max_logit).exp();
        sum += *a;
    }
    for a in alphas.iter_mut() {
        *a /= sum;
    }
    Ok(())
}

/// A bank of `n >= 2` policies sharing model, dt and horizon, blended at a temperature.
#[derive(Debug, Clone, PartialEq)]
pub struct BlendedPolicy<const NX: usize, const NU: usize> {
    policies: Vec<PolicyTable<NX, NU>>,
    temperature: f64,
    bounds: ControlBounds<NU>,
}

impl<const NX: usize, const NU: usize> BlendedPolicy<NX, NU> {
    /// `temperature` is lambda (> 0, `inf` allowed: alpha = w); `bounds` are the actuator's.
    pub fn new(policies: Vec<PolicyTable<NX, NU>>, temperature: f64, bounds: ControlBounds<NU>) -> Result<Self, Error> {
        if policies.len() < 2 || policies.len() > MAX_POLICIES {
            return invalid("policies", format!("a bank needs 2 to {MAX_POLICIES} policies, got {}", policies.len()));
        }
        let (n, dt) = (policies[0].horizon(), policies[0].dt());
        for (i, p) in policies.iter().enumerate() {
            if p.horizon() != n {
                return invalid("policies", format!("policy {i} has horizon {} but policy 0 has {n}", p.horizon()));
            }
            if (p.dt() - dt).abs() > 1e-12 * dt {
                return invalid("policies", format!("policy {i} has dt {} but policy 0 has {dt}", p.dt()));
            }
        }
        if !(temperature > 0.0) {
            return invalid("temperature", format!("must be > 0, got {temperature}"));
        }
        Ok(Self { policies, temperature, bounds })
    }

    pub fn len(&self) -> usize {
        self.policies.len()
    }
    pub fn is_empty(&self) -> bool {
        self.policies.is_empty()
    }
    pub fn horizon(&self) -> usize {
        self.policies[0].horizon()
    }
    pub fn dt(&self) -> f64 {
        self.policies[0].dt()
    }
    pub fn temperature(&self) -> f64 {
        self.temperature
    }
    pub fn bounds(&self) -> &ControlBounds<NU> {
        &self.bounds
    }
    pub fn policies(&self) -> &[PolicyTable<NX, NU>] {
        &self.policies
    }

    /// The command held outside the horizon: the actuator's lowest admissible command
    /// nearest zero (0 MPa for the PAMs: vent).
    pub fn safe_command(&self) -> SVector<f64, NU> {
        self.bounds.clamp(&SVector::zeros())
    }

    /// Mixing coefficients at `x`, step `k` (values at `min(k, N)`), into `alphas[..n]`.
    /// Errors if the weights are invalid (see [`check_bank_weights`]).
    pub fn alphas(&self, x: &SVector<f64, NX>, k: usize, weights: &[f64], alphas: &mut [f64]) -> Result<(), Error> {
        let n = self.len();
        if weights.len() != n {
            return check_bank_weights(weights, n);
        }
        let k = k.min(self.horizon());
        let mut values = [0.0; MAX_POLICIES];
        for (v, p) in values.iter_mut().zip(&self.policies) {
            *v = p.value_at(x, k);
        }
        blend_weights(&values[..n], &weights[..n], self.temperature, &mut alphas[..n])
    }

    /// Blended command at `x`, step `k`; `alphas[..n]` receives the mixing coefficients.
    /// Past the horizon: [`BlendedPolicy::safe_command`].
    pub fn control(&self, x: &SVector<f64, NX>, k: usize, weights: &[f64], alphas: &mut [f64]) -> Result<SVector<f64, NU>, Error> {
        self.alphas(x, k, weights, alphas)?;
        if k >= self.horizon() {
            return Ok(self.safe_command());
        }
        let mut u = SVector::<f64, NU>::zeros();
        for (p, a) in self.policies.iter().zip(alphas.iter()) {
            u += self.bounds.clamp(&p.policy_control(x, k)) * *a;
        }
        Ok(self.bounds.clamp(&u))
    }

    /// Blended command at `x` and a real phase `s` (knots, `0 <= s`): each policy's value and
    /// local law are those of the knots `k = floor(s)` and `k + 1` mixed linearly,
    ///
    /// ```text
    /// v_i(x, s) = (1 - f) v_i(x, k) + f v_i(x, k + 1),   u_i(x, s) = (1 - f) u_i(x, k) + f u_i(x, k + 1),   f = s - k
    /// ```
    /// (the law of knot `N - 1` is held up to `N`), then blended as in [`BlendedPolicy::control`].
    /// At an integer phase it is `control(x, k, ..)` exactly; at `s >= N` the safe command.
    pub fn control_at_phase(&self, x: &SVector<f64, NX>, s: f64, weights: &[f64], alphas: &mut [f64]) -> Result<SVector<f64, NU>, Error> {
        let n_knots = self.horizon();
        let k = s.floor();
        let f = s - k;
        let k = if k > 0.0 { k as usize } else { 0 };
        if f == 0.0 || k >= n_knots {
            return self.control(x, k, weights, alphas);
        }
        let n = self.len();
        if weights.len() != n {
            return check_bank_weights(weights, n).map(|_| self.safe_command());
        }
        let mut values = [0.0; MAX_POLICIES];
        for (v, p) in values.iter_mut().zip(&self.policies) {
            *v = (1.0 - f) * p.value_at(x, k) + f * p.value_at(x, k + 1);
        }
        blend_weights(&values[..n], weights, self.temperature, &mut alphas[..n])?;
        let next = (k + 1).min(n_knots - 1);
        let mut u = SVector::<f64, NU>::zeros();
        for (p, a) in self.policies.iter().zip(alphas.iter()) {
            let law = p.policy_control(x, k) * (1.0 - f) + p.policy_control(x, next) * f;
            u += self.bounds.clamp(&law) * *a;
        }
        Ok(self.bounds.clamp(&u))
    }

    /// Closed loop of the blended policy on `model` from `x0` over the horizon.
    pub fn rollout<M: Dynamics<NX, NU>>(&self, model: &M, x0: &SVector<f64, NX>, weights: &[f64]) -> Result<Vec<SVector<f64, NX>>, Error> {
        check_bank_weights(weights, self.len())?;
        let mut alphas = [0.0; MAX_POLICIES];
        let mut xs = Vec::with_capacity(self.horizon() + 1);
        xs.push(*x0);
        for k in 0..self.horizon() {
            let u = self.control(&xs[k], k, weights, &mut alphas)?;
            let next = model.step(&xs[k], &u, self.dt());
            xs.push(next);
        }
        Ok(xs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn alphas(values: &[f64], weights: &[f64], temperature: f64) -> Vec<f64> {
        let mut a = vec![0.0; values.len()];
        blend_weights(values, weights, temperature, &mut a).unwrap();
        a
    }

    #[test]
    fn huge_values_do_not_underflow() {
        let a = alphas(&[1e6, 1e6 + 1.0], &[0.5, 0.5], 1.0);
        let expected = 1.0 / (1.0 + (-1.0f64).exp());
        assert!((a[0] - expected).abs() < 1e-15);
        assert!((a[0] + a[1] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn infinite_temperature_returns_the_weights() {
        let a = alphas(&[3.0, 1.0, 2.0], &[0.2, 0.3, 0.5], f64::INFINITY);
        assert!((a[0] - 0.2).abs() < 1e-15 && (a[2] - 0.5).abs() < 1e-15);
    }

    #[test]
    fn zero_weight_gives_zero_alpha_for_any_values() {
        assert_eq!(alphas(&[0.0, 100.0], &[0.0, 1.0], 1.0), [0.0, 1.0]);
        for v in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 1e308, -1e308, f64::MAX] {
            for w in [v, -v, 0.0, 1e300] {
                let a = alphas(&[v, w, 1.0], &[0.0, 1.0, 2.0], 1e-300);
                assert_eq!(a[0], 0.0, "values {v} {w}");
                assert!((a.iter().sum::<f64>() - 1.0).abs() < 1e-15, "{a:?}");
                assert!(a.iter().all(|x| x.is_finite() && *x >= 0.0));
            }
        }
        // The overflow case of the old fallback: weights [0, 1] give alphas [0, 1].
        assert_eq!(alphas(&[f64::MAX, -f64::MAX], &[0.0, 1.0], 1e-10), [0.0, 1.0]);
        assert_eq!(alphas(&[1.0, f64::INFINITY], &[0.0, 1.0], 1.0), [0.0, 1.0]);
        // All supported values +inf: the weights normalised.
        let a = alphas(&[f64::INFINITY, f64::INFINITY], &[1.0, 3.0], 1.0);
        assert!((a[0] - 0.25).abs() < 1e-15 && (a[1] - 0.75).abs() < 1e-15);
    }

    #[test]
    fn bank_weights_need_one_per_policy() {
        assert!(check_bank_weights(&[0.5, 0.5], 2).is_ok());
        let e = check_bank_weights(&[1.0], 2).unwrap_err();
        assert_eq!(e.to_string(), "weights: must have shape (2,), got (1,)");
        assert!(check_bank_weights(&[1.0, -1.0], 2).is_err());
    }

    #[test]
    fn bank_model_is_given_or_the_first_items_and_must_agree() {
        assert_eq!(bank_model(Some(&1), &[None, Some(1)]), Ok(1));
        assert_eq!(bank_model(None, &[Some(2), Some(2), None]), Ok(2));
        assert_eq!(bank_model::<i32>(None, &[None, Some(2)]), Err(Error::MissingModel));
        assert_eq!(bank_model::<i32>(None, &[]), Err(Error::MissingModel));
        assert_eq!(bank_model(Some(&1), &[Some(1), Some(3)]), Err(Error::ModelMismatch { index: 1 }));
        assert_eq!(bank_model(None, &[Some(2), Some(3)]), Err(Error::ModelMismatch { index: 1 }));
    }

    #[test]
    fn all_zero_negative_or_non_finite_weights_are_errors() {
        let mut a = [0.0; 2];
        assert!(blend_weights(&[0.0, 1.0], &[0.0, 0.0], 1.0, &mut a).is_err());
        assert!(blend_weights(&[0.0, 1.0], &[-1.0, 2.0], 1.0, &mut a).is_err());
        assert!(blend_weights(&[0.0, 1.0], &[f64::NAN, 1.0], 1.0, &mut a).is_err());
        assert!(blend_weights(&[0.0, 1.0], &[f64::INFINITY, 1.0], 1.0, &mut a).is_err());
    }
}

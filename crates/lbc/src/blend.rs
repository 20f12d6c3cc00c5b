//! Mixing coefficients `alpha_i = softmax_i(log w_i - v_i / lambda)` in log-sum-exp form.

/// Write `alpha_i ∝ w_i exp(-v_i / temperature)` into `alphas`, never exponentiating a raw
/// value. Zero weights give zero alphas; if every term is excluded, falls back to `w`
/// normalised (or uniform).
pub fn blend_weights(values: &[f64], weights: &[f64], temperature: f64, alphas: &mut [f64]) {
    let n = values.len();
    debug_assert!(weights.len() == n && alphas.len() == n);
    let mut max_logit = f64::NEG_INFINITY;
    for i in 0..n {
        let logit = if weights[i] > 0.0 && values[i].is_finite() { weights[i].ln() - values[i] / temperature } else { f64::NEG_INFINITY };
        alphas[i] = logit;
        max_logit = max_logit.max(logit);
    }
    if !max_logit.is_finite() {
        let total: f64 = weights.iter().filter(|w| w.is_finite() && **w > 0.0).sum();
        for i in 0..n {
            alphas[i] = if total > 0.0 && weights[i].is_finite() && weights[i] > 0.0 { weights[i] / total } else { 1.0 / n as f64 };
        }
        return;
    }
    let mut sum = 0.0;
    for a in alphas.iter_mut() {
        *a = (*a - max_logit).exp();
        sum += *a;
    }
    for a in alphas.iter_mut() {
        *a /= sum;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huge_values_do_not_underflow() {
        let mut a = [0.0; 2];
        blend_weights(&[1e6, 1e6 + 1.0], &[0.5, 0.5], 1.0, &mut a);
        let expected = 1.0 / (1.0 + (-1.0f64).exp());
        assert!((a[0] - expected).abs() < 1e-15);
        assert!((a[0] + a[1] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn infinite_temperature_returns_the_weights() {
        let mut a = [0.0; 3];
        blend_weights(&[3.0, 1.0, 2.0], &[0.2, 0.3, 0.5], f64::INFINITY, &mut a);
        assert!((a[0] - 0.2).abs() < 1e-15 && (a[2] - 0.5).abs() < 1e-15);
    }
}

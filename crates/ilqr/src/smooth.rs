//! Smooth scalar functions shared by the PAM model and the joint-range cost.

/// Logistic sigmoid, stable for large |z|.
pub fn sigmoid(z: f64) -> f64 {
    if z >= 0.0 {
        1.0 / (1.0 + (-z).exp())
    } else {
        let e = z.exp();
        e / (1.0 + e)
    }
}

/// `ln(1 + e^z)`, stable for large |z| (never overflows).
pub fn softplus(z: f64) -> f64 {
    z.max(0.0) + (-z.abs()).exp().ln_1p()
}

/// Clamp that maps NaN to `lo`: the safe side for pressures (venting).
pub fn clamp_safe(v: f64, lo: f64, hi: f64) -> f64 {
    if v.is_nan() {
        lo
    } else {
        v.clamp(lo, hi)
    }
}

/// Derivative of [`clamp_safe`] as used in Jacobians: 1 on the closed interval, 0 outside.
///
/// At the boundary the inward one-sided derivative is taken, so a control resting on its
/// limit still shows the solver what moving it inward would do.
pub fn clamp_slope(v: f64, lo: f64, hi: f64) -> f64 {
    if v >= lo && v <= hi {
        1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn softplus_is_stable_and_matches_the_formula() {
        for z in [-800.0, -30.0, -1.0, 0.0, 0.5, 30.0, 800.0] {
            let s = softplus(z);
            assert!(s.is_finite());
            if z.abs() < 30.0 {
                assert!((s - (1.0f64 + z.exp()).ln()).abs() < 1e-14);
            }
        }
        assert_eq!(softplus(800.0), 800.0);
    }

    #[test]
    fn sigmoid_is_the_derivative_of_softplus() {
        for z in [-5.0, -0.3, 0.0, 0.7, 4.0] {
            let h = 1e-6;
            let fd = (softplus(z + h) - softplus(z - h)) / (2.0 * h);
            assert!((fd - sigmoid(z)).abs() < 1e-9);
        }
    }

    #[test]
    fn clamp_safe_vents_nan() {
        assert_eq!(clamp_safe(f64::NAN, 0.0, 0.8), 0.0);
        assert_eq!(clamp_safe(f64::INFINITY, 0.0, 0.8), 0.8);
        assert_eq!(clamp_safe(f64::NEG_INFINITY, 0.0, 0.8), 0.0);
    }
}

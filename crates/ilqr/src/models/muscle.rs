//! Hill-type muscle after Li & Todorov (2004), whose curves are those of Brown, Cheng &
//! Loeb's model of mammalian muscle (Brown, Scott & Loeb 1996; Brown, Cheng & Loeb 1999),
//! plus the parallel elastic element of Cheng, Brown & Loeb (2000).
//!
//! One muscle, with normalised length `l` (fascicle length / optimal length `L0`) and
//! normalised velocity `v` (`L0`/s, positive when lengthening), produces the tension
//!
//! ```text
//! T = F_max [ A(a, l) (F_L(l) F_V(l, v) + F_P(l)) + c_pe F_PE(l) ]
//! A(a, l)   = 1 - exp(-(a / (0.56 N_f(l)))^N_f(l)),     N_f(l) = 2.11 + 4.16 (1/l - 1)
//! F_L(l)    = exp(-|(l^1.93 - 1) / 1.03|^1.87)
//! F_V(l, v) = (-5.72 - v) / (-5.72 + (1.38 + 2.09 l) v)                   v <= 0
//!           = (0.62 - (-3.12 + 4.21 l - 2.67 l^2) v) / (0.62 + v)          v > 0
//! F_P(l)    = -0.02 exp(13.8 - 18.7 l)        (resists compression below l ~ 0.75)
//! F_PE(l)   = 23.0 * 0.046 ln(1 + exp((l / 1.3 - 1.17) / 0.046))   (resists stretch past l ~ 1.4)
//! ```
//!
//! `A`, `F_L`, `F_V` and `F_P` are Li & Todorov's (2004, section 5), which take them from
//! Brown, Cheng & Loeb (1999); `a` is the activation in [0, 1]. Li & Todorov have no stretch
//! element; `F_PE` is the "PE1" element of Cheng, Brown & Loeb (2000, Virtual Muscle:
//! `c1 = 23.0`, `k1 = 0.046`, `Lr1 = 1.17`, length over `L_max`), with `L_max = 1.3 L0`, the
//! upper end of the range the active curves are fitted on (our choice: Virtual Muscle takes
//! `L_max` per muscle, the longest length in its physiological range), scaled by `c_pe`
//! (`passive_stretch`, 0 switches it off, as in Li & Todorov). Up to `l = 1.0` it is below
//! 2e-4 `F_max` and at `l = 1.3` 2.6 %: the muscle is slack; at `l = 1.52` it is 0.73 and at
//! `l = 1.7` 3.2 `F_max`.
//!
//! Smoothness, so the Jacobians exist everywhere an optimiser goes:
//! - The two `F_V` branches meet at `v = 0` with slopes 0.78 and 0.94 (at `l = 1`); they are
//!   blended by a logistic switch of width [`VELOCITY_SWITCH_WIDTH`] (0.01 `L0`/s), which
//!   moves `F_V` by at most `0.28 w |slope difference|` (at most 3e-3, i.e. 0.3 % of the
//!   isometric force, at `l = 1.3` where the slopes differ most).
//! - The active curves are fitted for `0.5 <= l <= 1.3` (Brown et al. 1996 measured 0.5-1.4
//!   `L0`); `N_f` turns below 1 past `l = 1.36`, where `A` loses its derivative at `a = 0`,
//!   and negative past `l = 1.5`. `A`, `F_L`, `F_V`, `F_P` are therefore evaluated at `l`
//!   clamped to `[0.5, 1.3]` (the Jacobian is the inward one-sided derivative on the clamp,
//!   zero outside). `F_PE` uses the unclamped length, so a muscle stretched past the range
//!   still resists.
//!
//! Activation dynamics (Li & Todorov 2004): `da/dt = (u - a) / t(u, a)` with
//! `t = t_deact + u (t_act - t_deact)` while activating (`u > a`) and `t = t_deact` otherwise,
//! `t_act = 50 ms`, `t_deact = 66 ms` (Li & Todorov). Reported human values span roughly
//! 10-50 ms for activation and 30-100 ms for deactivation (reviews: Zajac 1989; Winters &
//! Stark 1988), deactivation always the slower. The switch `u > a` is a
//! logistic `s = sigmoid(k (u - a))` of steepness `k` ([`ActivationDynamics::steepness`],
//! default 100 per unit activation), as the PAM's rise/fall switch in `pam.rs`:
//! `t = t_deact + s u (t_act - t_deact)`.

use crate::smooth::{clamp_safe, clamp_slope, sigmoid, softplus};
use crate::Error;

/// `F_L`: `exp(-|(l^BETA - 1) / OMEGA|^RHO)` (Brown et al. 1999; Li & Todorov 2004).
pub const FL_BETA: f64 = 1.93;
pub const FL_OMEGA: f64 = 1.03;
pub const FL_RHO: f64 = 1.87;
/// `F_V`, shortening: `(VMAX - v) / (VMAX + (CV0 + CV1 l) v)`.
pub const FV_VMAX: f64 = -5.72;
pub const FV_CV0: f64 = 1.38;
pub const FV_CV1: f64 = 2.09;
/// `F_V`, lengthening: `(BV - (AV0 + AV1 l + AV2 l^2) v) / (BV + v)`.
pub const FV_BV: f64 = 0.62;
pub const FV_AV0: f64 = -3.12;
pub const FV_AV1: f64 = 4.21;
pub const FV_AV2: f64 = -2.67;
/// `F_P = FP_C exp(FP_K0 - FP_K1 l)` (Li & Todorov's passive term).
pub const FP_C: f64 = -0.02;
pub const FP_K0: f64 = 13.8;
pub const FP_K1: f64 = 18.7;
/// `N_f = NF0 + NF1 (1/l - 1)`, `A = 1 - exp(-(a / (AF N_f))^N_f)`.
pub const NF0: f64 = 2.11;
pub const NF1: f64 = 4.16;
pub const AF: f64 = 0.56;
/// Parallel elastic element `PE_C1 PE_K1 softplus((l / PE_LMAX - PE_LR1) / PE_K1)` (Cheng et
/// al. 2000; `PE_LMAX` ours).
pub const PE_C1: f64 = 23.0;
pub const PE_K1: f64 = 0.046;
pub const PE_LR1: f64 = 1.17;
pub const PE_LMAX: f64 = 1.3;
/// Range of normalised length over which the active curves are evaluated.
pub const LENGTH_RANGE: (f64, f64) = (0.5, 1.3);
/// Width of the logistic blend of the two force-velocity branches (`L0`/s).
pub const VELOCITY_SWITCH_WIDTH: f64 = 0.01;

/// A scalar curve value and its derivative.
type Curve = (f64, f64);

/// `y = (l^BETA - 1) / OMEGA` and `F_L(l) = exp(-|y|^RHO)`: the value alone, for the plain
/// step (which needs no derivatives: two of the four `powf` of [`force_length`] spared).
#[inline]
fn force_length_value(l: f64) -> (f64, f64) {
    let y = (l.powf(FL_BETA) - 1.0) / FL_OMEGA;
    (y, (-y.abs().powf(FL_RHO)).exp())
}

/// `F_L(l)` and `dF_L/dl`.
pub fn force_length(l: f64) -> Curve {
    let (y, f) = force_length_value(l);
    let dy = FL_BETA * l.powf(FL_BETA - 1.0) / FL_OMEGA;
    let dg = FL_RHO * y.abs().powf(FL_RHO - 1.0) * y.signum();
    (f, -f * dg * dy)
}

/// Numerator, denominator and the slope factor `b` of the shortening branch.
#[inline]
fn fv_shortening_parts(l: f64, v: f64) -> (f64, f64, f64) {
    let b = FV_CV0 + FV_CV1 * l;
    (FV_VMAX - v, FV_VMAX + b * v, b)
}

fn fv_shortening(l: f64, v: f64) -> (f64, f64, f64) {
    let (num, den, b) = fv_shortening_parts(l, v);
    (num / den, -num * FV_CV1 * v / (den * den), (-den - num * b) / (den * den))
}

/// Numerator, denominator and the coefficient `c(l)` of the lengthening branch.
#[inline]
fn fv_lengthening_parts(l: f64, v: f64) -> (f64, f64, f64) {
    let c = FV_AV0 + FV_AV1 * l + FV_AV2 * l * l;
    (FV_BV - c * v, FV_BV + v, c)
}

fn fv_lengthening(l: f64, v: f64) -> (f64, f64, f64) {
    let (num, den, c) = fv_lengthening_parts(l, v);
    (num / den, -(FV_AV1 + 2.0 * FV_AV2 * l) * v / den, (-c * den - num) / (den * den))
}

/// A branch's value `num / den`.
#[inline]
fn ratio((num, den, _): (f64, f64, f64)) -> f64 {
    num / den
}

/// `F_V(l, v)` alone (the same arithmetic as [`force_velocity`]'s value).
#[inline]
fn force_velocity_value(l: f64, v: f64) -> f64 {
    let z = v / VELOCITY_SWITCH_WIDTH;
    if z <= -40.0 {
        return ratio(fv_shortening_parts(l, v));
    }
    if z >= 40.0 {
        return ratio(fv_lengthening_parts(l, v));
    }
    let s = sigmoid(z);
    (1.0 - s) * ratio(fv_shortening_parts(l, v)) + s * ratio(fv_lengthening_parts(l, v))
}

/// `F_V(l, v)` with `dF_V/dl` and `dF_V/dv` (the two branches blended at `v = 0`).
pub fn force_velocity(l: f64, v: f64) -> (f64, f64, f64) {
    let z = v / VELOCITY_SWITCH_WIDTH;
    // Each branch has a pole on the other side of v = 0; evaluate it only where it counts.
    if z <= -40.0 {
        return fv_shortening(l, v);
    }
    if z >= 40.0 {
        return fv_lengthening(l, v);
    }
    let (fs, fs_l, fs_v) = fv_shortening(l, v);
    let (fl, fl_l, fl_v) = fv_lengthening(l, v);
    let s = sigmoid(z);
    let ds = s * (1.0 - s) / VELOCITY_SWITCH_WIDTH;
    ((1.0 - s) * fs + s * fl, (1.0 - s) * fs_l + s * fl_l, (1.0 - s) * fs_v + s * fl_v + (fl - fs) * ds)
}

/// `F_P(l)` (compression element) and its derivative.
pub fn compression(l: f64) -> Curve {
    let f = FP_C * (FP_K0 - FP_K1 * l).exp();
    (f, -FP_K1 * f)
}

/// `F_PE(l)` (stretch element) and its derivative, in units of `F_max`.
pub fn passive_stretch(l: f64) -> Curve {
    let z = (l / PE_LMAX - PE_LR1) / PE_K1;
    (PE_C1 * PE_K1 * softplus(z), PE_C1 * sigmoid(z) / PE_LMAX)
}

/// `N_f(l)`, `z = a / (AF N_f)`, `z^N_f` and `exp(-z^N_f) = 1 - A`, for `a > 0`.
#[inline]
fn activation_frequency_parts(a: f64, l: f64) -> (f64, f64, f64, f64) {
    let nf = NF0 + NF1 * (1.0 / l - 1.0);
    let z = a / (AF * nf);
    let zp = (nf * z.ln()).exp();
    (nf, z, zp, (-zp).exp())
}

/// `A(a, l)` alone (the same arithmetic as [`activation_frequency`]'s value).
#[inline]
fn activation_frequency_value(a: f64, l: f64) -> f64 {
    if a <= 0.0 {
        return 0.0;
    }
    1.0 - activation_frequency_parts(a, l).3
}

/// `A(a, l)` with `dA/da` and `dA/dl`, for `a >= 0` and `l` in [`LENGTH_RANGE`].
pub fn activation_frequency(a: f64, l: f64) -> (f64, f64, f64) {
    if a <= 0.0 {
        // N_f > 1 on the length range, so A and both derivatives vanish at a = 0.
        return (0.0, 0.0, 0.0);
    }
    let (nf, z, zp, e) = activation_frequency_parts(a, l);
    let dnf_dl = -NF1 / (l * l);
    let da = e * nf * zp / a;
    let dnf = e * zp * (z.ln() - 1.0);
    (1.0 - e, da, dnf * dnf_dl)
}

/// Tension in units of `F_max` and its partial derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tension {
    pub tension: f64,
    pub d_activation: f64,
    /// per unit normalised length
    pub d_length: f64,
    /// per `L0`/s
    pub d_velocity: f64,
}

/// `T / F_max` at activation `a` (clamped to [0, 1]), normalised length `l` and velocity `v`;
/// `passive` scales the stretch element.
pub fn tension(a: f64, l: f64, v: f64, passive: f64) -> Tension {
    let (lo, hi) = LENGTH_RANGE;
    let (a_c, sa) = (clamp_safe(a, 0.0, 1.0), clamp_slope(a, 0.0, 1.0));
    let (l_c, sl) = (l.clamp(lo, hi), clamp_slope(l, lo, hi));
    let (fl, dfl) = force_length(l_c);
    let (fv, dfv_l, dfv_v) = force_velocity(l_c, v);
    let (fp, dfp) = compression(l_c);
    let (act, dact_a, dact_l) = activation_frequency(a_c, l_c);
    let (pe, dpe) = if passive == 0.0 { (0.0, 0.0) } else { passive_stretch(l) };
    let inner = fl * fv + fp;
    Tension {
        tension: act * inner + passive * pe,
        d_activation: dact_a * inner * sa,
        d_length: (dact_l * inner + act * (dfl * fv + fl * dfv_l + dfp)) * sl + passive * dpe,
        d_velocity: act * fl * dfv_v,
    }
}

/// [`tension`]'s value alone, from the same arithmetic (bit for bit): the plain model step
/// needs no derivatives, and skipping them halves its cost.
pub fn tension_value(a: f64, l: f64, v: f64, passive: f64) -> f64 {
    let (lo, hi) = LENGTH_RANGE;
    let l_c = l.clamp(lo, hi);
    let fl = force_length_value(l_c).1;
    let fv = force_velocity_value(l_c, v);
    let fp = compression(l_c).0;
    let act = activation_frequency_value(clamp_safe(a, 0.0, 1.0), l_c);
    let pe = if passive == 0.0 { 0.0 } else { passive_stretch(l).0 };
    act * (fl * fv + fp) + passive * pe
}

/// First-order activation dynamics with activation faster than deactivation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActivationDynamics {
    /// Time constant at full excitation while activating (s): Li & Todorov 50 ms.
    pub t_act: f64,
    /// Time constant while deactivating (s): Li & Todorov 66 ms.
    pub t_deact: f64,
    /// Steepness of the smooth activating/deactivating switch (per unit of `u - a`).
    pub steepness: f64,
}

impl Default for ActivationDynamics {
    fn default() -> Self {
        Self { t_act: 0.050, t_deact: 0.066, steepness: 100.0 }
    }
}

/// One activation step and its partial derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActivationStep {
    pub activation: f64,
    pub d_activation: f64,
    pub d_excitation: f64,
}

impl ActivationDynamics {
    pub fn validate(&self) -> Result<(), Error> {
        for (name, v) in [("t_act", self.t_act), ("t_deact", self.t_deact), ("activation_steepness", self.steepness)] {
            if !v.is_finite() {
                return Err(Error::NonFinite { name });
            }
        }
        for (name, v) in [("t_act", self.t_act), ("t_deact", self.t_deact)] {
            if v <= 0.0 {
                return Err(Error::NotPositive { name, value: v });
            }
        }
        if self.steepness < 0.0 {
            return Err(Error::Negative { name: "activation_steepness", value: self.steepness });
        }
        Ok(())
    }

    /// The time constant `t(u, a)` and its derivatives with respect to `u` and `a`.
    pub fn time_constant(&self, u: f64, a: f64) -> (f64, f64, f64) {
        let span = self.t_act - self.t_deact;
        let s = sigmoid(self.steepness * (u - a));
        let ds = self.steepness * s * (1.0 - s);
        (self.t_deact + s * u * span, (s + u * ds) * span, -u * ds * span)
    }

    /// One explicit-Euler step of `da/dt = (u - a) / t(u, a)`; `u` and `a` are taken in
    /// [0, 1] (NaN as 0), and so is the result.
    pub fn step(&self, a: f64, u: f64, dt: f64) -> ActivationStep {
        let (a_in, u_in) = (clamp_safe(a, 0.0, 1.0), clamp_safe(u, 0.0, 1.0));
        let e = u_in - a_in;
        let (t, dt_u, dt_a) = self.time_constant(u_in, a_in);
        let raw = a_in + dt * e / t;
        let d_u = dt * (1.0 / t - e * dt_u / (t * t));
        let d_a = 1.0 + dt * (-1.0 / t - e * dt_a / (t * t));
        let out = clamp_slope(raw, 0.0, 1.0);
        ActivationStep {
            activation: clamp_safe(raw, 0.0, 1.0),
            d_activation: d_a * out * clamp_slope(a, 0.0, 1.0),
            d_excitation: d_u * out * clamp_slope(u, 0.0, 1.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd(f: impl Fn(f64) -> f64, x: f64) -> f64 {
        let h = 1e-6;
        (f(x + h) - f(x - h)) / (2.0 * h)
    }

    #[test]
    fn curves_take_their_published_values_at_rest_length() {
        assert_eq!(force_length(1.0).0, 1.0);
        assert!((force_velocity(1.0, 0.0).0 - 1.0).abs() < 1e-12);
        // A(1, 1) = 1 - exp(-(1 / (0.56 * 2.11))^2.11)
        let expected = 1.0 - (-(1.0f64 / (0.56 * 2.11)).powf(2.11)).exp();
        assert!((activation_frequency(1.0, 1.0).0 - expected).abs() < 1e-14);
        assert!((expected - 0.5050).abs() < 1e-3, "{expected}");
    }

    #[test]
    fn curve_derivatives_match_finite_differences() {
        for &l in &[0.55, 0.8, 1.0, 1.12, 1.25, 1.5] {
            assert!((force_length(l).1 - fd(|x| force_length(x).0, l)).abs() < 1e-7);
            assert!((compression(l).1 - fd(|x| compression(x).0, l)).abs() < 1e-6);
            assert!((passive_stretch(l).1 - fd(|x| passive_stretch(x).0, l)).abs() < 1e-6);
            for &v in &[-3.0, -0.2, -0.004, 0.0, 0.003, 0.3, 2.0] {
                let (_, dl, dv) = force_velocity(l, v);
                assert!((dl - fd(|x| force_velocity(x, v).0, l)).abs() < 1e-6);
                assert!((dv - fd(|x| force_velocity(l, x).0, v)).abs() < 1e-5, "l={l} v={v}");
            }
            for &a in &[0.01, 0.3, 0.99] {
                let (_, da, dl) = activation_frequency(a, l);
                assert!((da - fd(|x| activation_frequency(x, l).0, a)).abs() < 1e-6);
                assert!((dl - fd(|x| activation_frequency(a, x).0, l)).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn the_value_alone_is_the_tension_bit_for_bit() {
        // The plain step uses `tension_value`, the linearisation `tension`: a line search
        // compares their trajectories, so they must not differ by a single bit.
        for &a in &[f64::NAN, -0.1, 0.0, 1e-9, 0.02, 0.3, 0.77, 1.0, 1.4] {
            for &l in &[0.3, 0.5, 0.61, 0.9, 1.0, 1.17, 1.3, 1.45, 1.8] {
                for &v in &[-9.0, -0.41, -0.4, -0.003, 0.0, 0.002, 0.4, 0.41, 6.0] {
                    for &passive in &[0.0, 1.0, 0.35] {
                        let (full, alone) = (tension(a, l, v, passive).tension, tension_value(a, l, v, passive));
                        assert_eq!(full.to_bits(), alone.to_bits(), "a={a} l={l} v={v} passive={passive}: {full} vs {alone}");
                    }
                }
            }
        }
    }

    #[test]
    fn velocity_blend_stays_close_to_the_published_branches() {
        for &l in &[0.6, 1.0, 1.3] {
            for i in -100..=100 {
                let v = f64::from(i) * 1e-3;
                let exact = if v <= 0.0 { fv_shortening(l, v).0 } else { fv_lengthening(l, v).0 };
                assert!((force_velocity(l, v).0 - exact).abs() < 3e-3, "l={l} v={v}");
            }
        }
    }

    #[test]
    fn activation_is_faster_than_deactivation() {
        let act = ActivationDynamics::default();
        let rise = act.time_constant(1.0, 0.0).0;
        let fall = act.time_constant(0.0, 1.0).0;
        assert!((rise - 0.050).abs() < 1e-12 && (fall - 0.066).abs() < 1e-12);
        for &(a, u, dt) in &[(f64::NAN, 0.5, 1e-3), (0.5, f64::INFINITY, 1.0), (-3.0, 7.0, 10.0), (2.0, -1.0, 0.01)] {
            let s = act.step(a, u, dt).activation;
            assert!((0.0..=1.0).contains(&s), "{a} {u} {dt} -> {s}");
        }
    }
}

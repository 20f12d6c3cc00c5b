//! Tondu-Lopez McKibben force, single-acting torque and first-order pressure lag
//! (Tondu & Lopez 2000, Chou & Hannaford 1996; time constants from the paper), and the
//! robot's burden at its joint: the bladder's elastic force at any pressure and the dry and
//! viscous friction of the braid and the joint.
//!
//! The joint torque of one PAM joint is
//!
//! ```text
//! tau = rp [ g pi r0^2 P max_s(shape(eps)) + F_el(eps_raw) ] + tau_f(P, qd)
//! F_el  = K w softplus((eps_p - eps_raw) / w)                  (bladder stretched below eps_p)
//! tau_f = -(tau_c + rp mu_b pi r0^2 P) tanh(qd / v_f) - b qd    (smooth Coulomb + viscous)
//! ```
//!
//! with `g` the force gain, `eps_raw = eps0 + rp (q - q0) / l0` the unclamped contraction.
//! The dry-friction step is smoothed by `tanh` over `v_f` (rad/s) so that iLQR has a
//! derivative; a throw moves at several rad/s, where the smoothed force is the Coulomb one.

use crate::smooth::{clamp_safe, clamp_slope, sigmoid, softplus};
use crate::Error;

/// The actuator's pressure limit (MPa), a safety limit: the most any `p_max` may be.
pub const PRESSURE_MAX: f64 = 0.8;

/// One pneumatic artificial muscle on a pulley. Lengths in m, angles in rad, pressure in MPa.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PamParams {
    /// Braid angle at rest (rad).
    pub alpha0: f64,
    /// Tondu-Lopez contraction correction `k`.
    pub k: f64,
    /// Rest length (m).
    pub l0: f64,
    /// Rest radius (m).
    pub r0: f64,
    /// Pulley radius (m).
    pub rp: f64,
    /// Joint angle at which the contraction is `eps0` (rad).
    pub q0: f64,
    pub eps0: f64,
    /// Upper contraction limit. Well past the free contraction (where the force vanishes,
    /// 0.298 with the defaults) and below `1/k`, so inside the joint range the cable's slack
    /// soft max acts and the clamp only guards far-out states.
    pub eps_max: f64,
    /// Hard pressure limit (MPa); the lower limit is 0.
    pub p_max: f64,
    /// Time constant while the torque rises (`Pref > P`), s.
    pub tc_rise: f64,
    /// Time constant otherwise, s.
    pub tc_fall: f64,
    /// Steepness of the smooth time-constant switch (1/MPa).
    pub kappa: f64,
    /// Width of the smooth `max(., 0)` on the Tondu-Lopez shape factor
    /// `a (1 - k eps)^2 - b` (dimensionless): the cable cannot push.
    pub slack_width: f64,
    /// Multiplier on the Tondu-Lopez force (1 = the model; a drawn robot's force error).
    pub force_gain: f64,
    /// Bladder stiffness `K` (N per unit contraction) once stretched below `passive_contraction`.
    pub passive_stiffness: f64,
    /// Contraction `eps_p` at which the bladder is unstretched.
    pub passive_contraction: f64,
    /// Width `w` of the smooth onset of the bladder force (contraction).
    pub passive_width: f64,
    /// Braid-on-bladder dry friction `mu_b`, a fraction of the end-cap force `pi r0^2 P`.
    pub braid_friction: f64,
    /// The robot joint's Coulomb friction `tau_c` (N m).
    pub joint_coulomb: f64,
    /// The robot joint's viscous friction `b` (N m s/rad).
    pub joint_viscous: f64,
    /// Speed `v_f` (rad/s) over which the dry friction's sign change is smoothed.
    pub friction_velocity: f64,
}

impl Default for PamParams {
    fn default() -> Self {
        Self {
            alpha0: 23f64.to_radians(),
            k: 1.25,
            l0: 0.30,
            r0: 0.010,
            rp: 0.03,
            q0: 0.0,
            eps0: 0.05,
            eps_max: 0.5,
            p_max: PRESSURE_MAX,
            tc_rise: 0.08,
            tc_fall: 0.4,
            kappa: 200.0,
            slack_width: 0.05,
            force_gain: 1.0,
            passive_stiffness: 0.0,
            passive_contraction: 0.0,
            passive_width: 0.01,
            braid_friction: 0.0,
            joint_coulomb: 0.0,
            joint_viscous: 0.0,
            friction_velocity: 0.1,
        }
    }
}

/// The braid-angle constants of the Tondu-Lopez force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TonduLopez {
    pub a: f64,
    pub b: f64,
}

/// PAM torque and its partial derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PamTorque {
    /// N m
    pub torque: f64,
    /// d torque / d P (N m / MPa)
    pub d_pressure: f64,
    /// d torque / d q (N m / rad)
    pub d_angle: f64,
    /// d torque / d qd (N m s / rad): the friction's
    pub d_velocity: f64,
}

/// The friction torque of one PAM joint and its partial derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PamFriction {
    /// N m (opposes `qd`)
    pub torque: f64,
    pub d_pressure: f64,
    pub d_velocity: f64,
}

/// One pressure-lag step and its partial derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PressureStep {
    pub pressure: f64,
    pub d_pressure: f64,
    pub d_pressure_ref: f64,
}

impl PamParams {
    pub fn validate(&self) -> Result<(), Error> {
        let fields = [
            ("alpha0", self.alpha0),
            ("k", self.k),
            ("l0", self.l0),
            ("r0", self.r0),
            ("rp", self.rp),
            ("q0", self.q0),
            ("eps0", self.eps0),
            ("eps_max", self.eps_max),
            ("p_max", self.p_max),
            ("tc_rise", self.tc_rise),
            ("tc_fall", self.tc_fall),
            ("kappa", self.kappa),
            ("slack_width", self.slack_width),
            ("force_gain", self.force_gain),
            ("passive_stiffness", self.passive_stiffness),
            ("passive_contraction", self.passive_contraction),
            ("passive_width", self.passive_width),
            ("braid_friction", self.braid_friction),
            ("joint_coulomb", self.joint_coulomb),
            ("joint_viscous", self.joint_viscous),
            ("friction_velocity", self.friction_velocity),
        ];
        for (name, v) in fields {
            if !v.is_finite() {
                return Err(Error::NonFinite { name });
            }
        }
        for (name, v) in [
            ("l0", self.l0),
            ("r0", self.r0),
            ("rp", self.rp),
            ("eps_max", self.eps_max),
            ("p_max", self.p_max),
            ("tc_rise", self.tc_rise),
            ("tc_fall", self.tc_fall),
            ("slack_width", self.slack_width),
            ("force_gain", self.force_gain),
            ("passive_width", self.passive_width),
            ("friction_velocity", self.friction_velocity),
        ] {
            if v <= 0.0 {
                return Err(Error::NotPositive { name, value: v });
            }
        }
        if !(self.alpha0 > 0.0 && self.alpha0 < std::f64::consts::FRAC_PI_2) {
            return Err(Error::Invalid { name: "alpha0", reason: format!("must be in (0, pi/2) rad, got {}", self.alpha0) });
        }
        crate::limits::check_time_constant("tc_rise", self.tc_rise)?;
        crate::limits::check_time_constant("tc_fall", self.tc_fall)?;
        for (name, v) in [
            ("kappa", self.kappa),
            ("passive_stiffness", self.passive_stiffness),
            ("braid_friction", self.braid_friction),
            ("joint_coulomb", self.joint_coulomb),
            ("joint_viscous", self.joint_viscous),
        ] {
            if v < 0.0 {
                return Err(Error::Negative { name, value: v });
            }
        }
        if self.p_max > PRESSURE_MAX {
            return Err(Error::Invalid { name: "p_max", reason: format!("must not exceed the {PRESSURE_MAX} MPa safety limit, got {}", self.p_max) });
        }
        crate::limits::check_pam_response(self)
    }

    /// Tondu-Lopez constants `a = 3 / tan^2(alpha0)`, `b = 1 / sin^2(alpha0)`; a plant
    /// computes them once rather than every step.
    pub fn tondu_lopez(&self) -> TonduLopez {
        let t = self.alpha0.tan();
        let s = self.alpha0.sin();
        TonduLopez { a: 3.0 / (t * t), b: 1.0 / (s * s) }
    }

    fn ab(&self) -> (f64, f64) {
        let c = self.tondu_lopez();
        (c.a, c.b)
    }

    /// Contraction `eps(q)` clamped to `[0, eps_max]`, and `d eps / d q`.
    pub fn contraction(&self, q: f64) -> (f64, f64) {
        let raw = self.eps0 + self.rp * (q - self.q0) / self.l0;
        (raw.clamp(0.0, self.eps_max), self.rp / self.l0 * clamp_slope(raw, 0.0, self.eps_max))
    }

    /// Force (N) at pressure `p` (MPa) and contraction `eps`, with `dF/dp`, `dF/deps`.
    pub fn force(&self, p: f64, eps: f64) -> (f64, f64, f64) {
        let (a, b) = self.ab();
        let area = std::f64::consts::PI * self.r0 * self.r0 * 1e6;
        let shape = a * (1.0 - self.k * eps).powi(2) - b;
        let f = area * p * shape;
        (f, area * shape, area * p * a * 2.0 * (1.0 - self.k * eps) * (-self.k))
    }

    /// Limit a pressure to `[0, p_max]`; NaN vents to 0.
    pub fn limit(&self, p: f64) -> f64 {
        clamp_safe(p, 0.0, self.p_max)
    }

    /// Joint torque `rp (g smooth_max(F, 0) + F_el)` at measured pressure `p` and joint angle `q`.
    ///
    /// Since `F = pi r0^2 P shape(eps)` with `P >= 0`, `max(F, 0) = pi r0^2 P max(shape, 0)`;
    /// the soft max acts on the shape factor, so zero pressure gives exactly the bladder's
    /// elastic torque (zero without one) and the torque stays affine in pressure.
    pub fn torque(&self, p: f64, q: f64) -> PamTorque {
        self.torque_with(&self.tondu_lopez(), p, q)
    }

    /// [`PamParams::torque`] with the Tondu-Lopez constants precomputed.
    pub fn torque_with(&self, c: &TonduLopez, p: f64, q: f64) -> PamTorque {
        let p_lim = self.limit(p);
        let (eps, deps_dq) = self.contraction(q);
        let TonduLopez { a, b } = *c;
        let area = std::f64::consts::PI * self.r0 * self.r0 * 1e6;
        let shape = a * (1.0 - self.k * eps).powi(2) - b;
        let s = self.slack_width;
        let taut = s * softplus(shape / s);
        let dtaut_deps = sigmoid(shape / s) * a * 2.0 * (1.0 - self.k * eps) * (-self.k);
        let g = self.force_gain;
        let (f_el, df_el_dq) = self.elastic_force(q);
        PamTorque {
            torque: self.rp * area * p_lim * taut * g + self.rp * f_el,
            d_pressure: self.rp * area * taut * clamp_slope(p, 0.0, self.p_max) * g,
            d_angle: self.rp * area * p_lim * dtaut_deps * deps_dq * g + self.rp * df_el_dq,
            d_velocity: 0.0,
        }
    }

    /// The bladder's elastic force `F_el = K w softplus((eps_p - eps_raw) / w)` (N) at joint
    /// angle `q`, and `dF_el / dq`. It pulls (flexes) once the muscle is stretched below
    /// `eps_p`, whatever the pressure, and vanishes smoothly once it is shorter; the raw
    /// contraction is not clamped, so a stretched bladder keeps stiffening.
    pub fn elastic_force(&self, q: f64) -> (f64, f64) {
        let (k, w) = (self.passive_stiffness, self.passive_width);
        let raw = self.eps0 + self.rp * (q - self.q0) / self.l0;
        let z = (self.passive_contraction - raw) / w;
        (k * w * softplus(z), -k * sigmoid(z) * self.rp / self.l0)
    }

    /// Friction torque `-(tau_c + rp mu_b pi r0^2 P) tanh(qd / v_f) - b qd` (N m) at measured
    /// pressure `p` and joint speed `qd`: the joint's Coulomb and viscous friction and the
    /// braid's dry friction on the bladder, which grows with the pressure that presses them
    /// together.
    pub fn friction(&self, p: f64, qd: f64) -> PamFriction {
        let area = std::f64::consts::PI * self.r0 * self.r0 * 1e6;
        let dry = self.joint_coulomb + self.rp * self.braid_friction * area * self.limit(p);
        let t = (qd / self.friction_velocity).tanh();
        PamFriction {
            torque: -dry * t - self.joint_viscous * qd,
            d_pressure: -self.rp * self.braid_friction * area * clamp_slope(p, 0.0, self.p_max) * t,
            d_velocity: -dry * (1.0 - t * t) / self.friction_velocity - self.joint_viscous,
        }
    }

    /// Whether this PAM joint carries no friction at all (the old, frictionless robot).
    pub fn frictionless(&self) -> bool {
        self.braid_friction == 0.0 && self.joint_coulomb == 0.0 && self.joint_viscous == 0.0
    }

    /// `1 / tc` as a smooth function of `Pref - P`: `1/tc_fall` ... `1/tc_rise`.
    pub fn inverse_time_constant(&self, pressure_error: f64) -> (f64, f64) {
        let span = 1.0 / self.tc_rise - 1.0 / self.tc_fall;
        let s = sigmoid(self.kappa * pressure_error);
        (1.0 / self.tc_fall + span * s, span * self.kappa * s * (1.0 - s))
    }

    /// One explicit-Euler step of `dP/dt = (Pref - P) / tc`, every pressure held in `[0, p_max]`.
    pub fn pressure_step(&self, p: f64, p_ref: f64, dt: f64) -> PressureStep {
        let (p_in, r_in) = (self.limit(p), self.limit(p_ref));
        let e = r_in - p_in;
        let (inv_tc, d_inv_tc) = self.inverse_time_constant(e);
        let raw = p_in + dt * e * inv_tc;
        let de = dt * (inv_tc + e * d_inv_tc); // d raw / d e
        let out_slope = clamp_slope(raw, 0.0, self.p_max);
        PressureStep {
            pressure: self.limit(raw),
            d_pressure: (1.0 - de) * out_slope * clamp_slope(p, 0.0, self.p_max),
            d_pressure_ref: de * out_slope * clamp_slope(p_ref, 0.0, self.p_max),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn force_table_matches_the_tondu_lopez_formula() {
        let pam = PamParams::default();
        let a = 3.0 / 23f64.to_radians().tan().powi(2);
        let b = 1.0 / 23f64.to_radians().sin().powi(2);
        let area = std::f64::consts::PI * 0.01f64.powi(2);
        for &p in &[0.0, 0.1, 0.4, 0.8] {
            for &eps in &[0.0, 0.05, 0.1, 0.2, 0.29] {
                let expected = area * p * 1e6 * (a * (1.0f64 - 1.25 * eps).powi(2) - b);
                let (f, _, _) = pam.force(p, eps);
                assert!((f - expected).abs() <= 1e-9 * expected.abs().max(1.0), "p={p} eps={eps}");
            }
        }
        // One number to read: 0.8 MPa at rest length gives about 2.54 kN.
        let (f, _, _) = pam.force(0.8, 0.0);
        assert!((f - 2538.0).abs() < 5.0, "{f}");
    }

    #[test]
    fn torque_is_single_acting() {
        let pam = PamParams::default();
        // Past the free contraction the formula turns negative; the cable goes slack.
        // Past the free contraction (eps = 0.298, q = 2.48 rad) the formula turns negative.
        let t = pam.torque(0.8, 3.0);
        assert!(pam.force(0.8, pam.contraction(3.0).0).0 < -300.0);
        assert!(t.torque >= 0.0 && t.torque < 1e-9, "{}", t.torque);
        assert_eq!(pam.torque(0.0, 0.3).torque, 0.0);
        // Away from the slack region the torque is rp * F.
        let (f, _, _) = pam.force(0.5, pam.contraction(0.3).0);
        assert!((pam.torque(0.5, 0.3).torque - 0.03 * f).abs() < 1e-9 * f);
    }

    #[test]
    fn contraction_is_clamped() {
        let pam = PamParams::default();
        assert_eq!(pam.contraction(-5.0).0, 0.0);
        assert_eq!(pam.contraction(50.0).0, pam.eps_max);
        assert!((pam.contraction(0.0).0 - 0.05).abs() < 1e-15);
    }

    fn step_response(pam: &PamParams, p0: f64, p_ref: f64, dt: f64) -> f64 {
        // Time until 63.2 % of the step is done.
        let target = p0 + (1.0 - (-1.0f64).exp()) * (p_ref - p0);
        let mut p = p0;
        let mut t = 0.0;
        while (p_ref > p0 && p < target) || (p_ref < p0 && p > target) {
            p = pam.pressure_step(p, p_ref, dt).pressure;
            t += dt;
        }
        t
    }

    #[test]
    fn step_responses_show_the_rise_and_fall_time_constants() {
        let pam = PamParams::default();
        let rise = step_response(&pam, 0.0, 0.8, 1e-4);
        let fall = step_response(&pam, 0.8, 0.0, 1e-4);
        // Explicit Euler at dt = 0.1 ms is within dt of the continuous 63.2 % time, and the
        // smooth rise/fall switch is saturated over the whole measured part of the step, so
        // the measured constants are the parameters to 0.5 ms (0.083 s would fail).
        assert!((rise - 0.08).abs() < 5e-4, "rise {rise}");
        assert!((fall - 0.4).abs() < 5e-4, "fall {fall}");
    }

    #[test]
    fn pressures_never_leave_the_limits() {
        let pam = PamParams::default();
        for &p in &[f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -3.0, 0.0, 0.4, 0.8, 7.0] {
            for &r in &[f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1.0, 0.0, 0.8, 2.0] {
                for &dt in &[1e-3, 0.1, 10.0] {
                    let s = pam.pressure_step(p, r, dt).pressure;
                    assert!((0.0..=0.8).contains(&s), "p={p} r={r} dt={dt} -> {s}");
                }
            }
        }
    }

    #[test]
    fn rejects_unsafe_limits() {
        let pam = PamParams { p_max: 0.9, ..Default::default() };
        assert!(matches!(pam.validate(), Err(Error::Invalid { name: "p_max", .. })));
        let pam = PamParams { tc_rise: 0.0, ..Default::default() };
        assert!(matches!(pam.validate(), Err(Error::NotPositive { name: "tc_rise", .. })));
    }

    fn burdened() -> PamParams {
        crate::testing::burdened_pam()
    }

    #[test]
    fn bladder_force_is_a_smooth_one_sided_spring() {
        // At 0 MPa only the bladder pulls: K (eps_p - eps) once stretched 3 w or more below eps_p,
        // nothing once well above it, K w ln 2 at eps_p itself.
        let pam = burdened();
        let q_at = |eps: f64| pam.q0 + (eps - pam.eps0) * pam.l0 / pam.rp;
        for &eps in &[-0.1, -0.06, -0.04] {
            let t = pam.torque(0.0, q_at(eps)).torque;
            let spring = pam.rp * 300.0 * (0.02 - eps);
            assert!((t - spring).abs() < 1e-3 * spring, "eps={eps}: {t} vs {spring}");
        }
        assert!(pam.torque(0.0, q_at(0.3)).torque < 1e-9);
        let at = pam.torque(0.0, q_at(0.02)).torque;
        assert!((at - pam.rp * 300.0 * 0.01 * 2f64.ln()).abs() < 1e-12, "{at}");
        // The derivative is the finite difference of the force.
        for &q in &[-1.0, -0.7, -0.5, -0.3, 0.5] {
            let h = 1e-6;
            let fd = (pam.elastic_force(q + h).0 - pam.elastic_force(q - h).0) / (2.0 * h);
            assert!((fd - pam.elastic_force(q).1).abs() < 1e-6 * fd.abs().max(1.0), "q={q}");
        }
    }

    #[test]
    fn friction_opposes_motion_and_its_derivatives_are_the_differences() {
        let pam = burdened();
        for &p in &[0.05, 0.2, 0.75] {
            for &qd in &[-5.0, -0.3, -0.05, 0.0, 0.02, 0.1, 4.0] {
                let f = pam.friction(p, qd);
                assert!(f.torque * qd <= 0.0, "p={p} qd={qd}: {}", f.torque);
                let h = 1e-6;
                let dv = (pam.friction(p, qd + h).torque - pam.friction(p, qd - h).torque) / (2.0 * h);
                let dp = (pam.friction(p + h, qd).torque - pam.friction(p - h, qd).torque) / (2.0 * h);
                assert!((dv - f.d_velocity).abs() < 1e-6 * dv.abs().max(1.0), "d/dqd at p={p} qd={qd}");
                assert!((dp - f.d_pressure).abs() < 1e-6 * dp.abs().max(1.0), "d/dp at p={p} qd={qd}");
            }
        }
        // Moving fast, the friction is the Coulomb level plus the braid's share and the viscous term.
        let area = std::f64::consts::PI * 0.01f64.powi(2) * 1e6;
        let expected = 0.4 + 0.03 * 0.1 * area * 0.5 + 0.05 * 5.0;
        assert!((pam.friction(0.5, 5.0).torque + expected).abs() < 1e-9, "{}", pam.friction(0.5, 5.0).torque);
    }

    #[test]
    fn the_default_pam_carries_no_burden() {
        let pam = PamParams::default();
        assert!(pam.frictionless());
        assert_eq!(pam.friction(0.5, 3.0).torque, 0.0);
        assert_eq!(pam.elastic_force(-2.0).0, 0.0);
        assert!(!burdened().frictionless());
    }

    #[test]
    fn rejects_a_negative_burden() {
        for (name, pam) in [
            ("joint_coulomb", PamParams { joint_coulomb: -0.1, ..Default::default() }),
            ("passive_stiffness", PamParams { passive_stiffness: -1.0, ..Default::default() }),
            ("braid_friction", PamParams { braid_friction: -0.1, ..Default::default() }),
        ] {
            assert!(matches!(pam.validate(), Err(Error::Negative { name: n, .. }) if n == name), "{name}");
        }
        let pam = PamParams { friction_velocity: 0.0, ..Default::default() };
        assert!(matches!(pam.validate(), Err(Error::NotPositive { name: "friction_velocity", .. })));
        let pam = PamParams { force_gain: 0.0, ..Default::default() };
        assert!(matches!(pam.validate(), Err(Error::NotPositive { name: "force_gain", .. })));
    }
}

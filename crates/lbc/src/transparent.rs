//! Transparency: the exoskeleton carries its own links and adds nothing, the usual baseline of
//! assistive robotics (gravity and inertia compensation).
//!
//! The torque the robot's own links need to follow the measured motion is their inverse
//! dynamics,
//!
//! ```text
//! tau_exo = M_e(q) qdd + C_e(q, qd) qd + G_e(q)   (= M_e(q) (qdd - fd_e(q, qd, 0)))
//! ```
//!
//! with `M_e, C_e, G_e` of the exoskeleton's links alone (a [`TwoLinkArm`] of their masses,
//! COMs and inertias on the wearer's joint axes; `fd_e` its forward dynamics). Each PAM joint's
//! torque is affine in its pressure at a given angle and speed (the Tondu-Lopez force, the
//! braid friction and the bladder's pull, [`PamParams`]):
//! `tau_j(P) = tau_j(0) + P (tau_j(P_max) - tau_j(0)) / P_max`, so the pressure whose torque is
//! `tau_exo,j` is
//!
//! ```text
//! P_j = (tau_exo,j - tau_j(0)) / c_j,   c_j = (tau_j(P_max) - tau_j(0)) / P_max,   then clamped to [0, P_max]
//! ```
//!
//! `tau_j(0)` holds the joint's friction and the bladder's elastic force, so the robot also
//! cancels its own drag where it can. A PAM only pulls (flexes): where the links need an
//! extension torque, or the passive torque already exceeds the need (`P_j <= 0`), the command is
//! exactly 0 MPa and the wearer carries the rest; where the cable is slack (`c_j` below
//! [`MIN_PRESSURE_GAIN`]) the PAM cannot help and vents too. The command is a static inversion:
//! the pressure reaches it through the PAM's lag (rise 0.08 s, fall 0.4 s), so the torque the
//! arm feels lags the need.
//!
//! The measured velocities are differentiated for `qdd`, `a_k = a_{k-1} + h/(T + h)
//! ((qd_k - qd_{k-1})/h - a_{k-1})` (a first-order low-pass of time constant
//! [`ACCELERATION_FILTER_S`] on the backward difference).

use ilqr::models::pam::TonduLopez;
use ilqr::models::{ArmPam, PamParams, TwoLinkArm};
use nalgebra::Vector2;

use crate::error::Error;

/// Time constant `T` of the acceleration estimate's low-pass (s). Assumption: 10 ms (16 Hz)
/// lies above a throw's 2-5 Hz content and damps the second difference of encoder noise.
pub const ACCELERATION_FILTER_S: f64 = 0.01;
/// The smallest pressure-to-torque gain (N m / MPa) at which a PAM is taken to pull.
pub const MIN_PRESSURE_GAIN: f64 = 1e-6;

/// Where a bank's model keeps its two PAM joints (none for a plant without PAMs).
pub trait PamJoints {
    fn pam_joints(&self) -> Option<[PamParams; 2]>;
}

impl PamJoints for ArmPam {
    fn pam_joints(&self) -> Option<[PamParams; 2]> {
        Some(*self.pams())
    }
}

impl PamJoints for TwoLinkArm {
    fn pam_joints(&self) -> Option<[PamParams; 2]> {
        None
    }
}

/// The exoskeleton's links and its PAM joints: the model transparency inverts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExoCompensation {
    links: TwoLinkArm,
    pams: [PamParams; 2],
    tondu_lopez: [TonduLopez; 2],
}

impl ExoCompensation {
    /// `links`: the robot's links alone; `pams`: its shoulder and elbow PAM joints.
    pub fn new(links: TwoLinkArm, pams: [PamParams; 2]) -> Result<Self, Error> {
        for p in &pams {
            p.validate().map_err(|e| Error::Invalid { name: "pams", reason: e.to_string() })?;
        }
        Ok(Self { links, pams, tondu_lopez: [pams[0].tondu_lopez(), pams[1].tondu_lopez()] })
    }

    pub fn links(&self) -> &TwoLinkArm {
        &self.links
    }

    pub fn pams(&self) -> &[PamParams; 2] {
        &self.pams
    }

    /// `M_e(q) qdd + C_e qd + G_e` (N m): what the links need to move as measured.
    pub fn link_torque(&self, q: &Vector2<f64>, qd: &Vector2<f64>, qdd: &Vector2<f64>) -> Vector2<f64> {
        let free = self.links.forward_dynamics(q, qd, &Vector2::zeros());
        self.links.mass_matrix(q[1]) * (qdd - free)
    }

    /// Torque of PAM joint `j` at pressure `p`, angle `q`, speed `qd` (force, bladder, friction).
    pub fn pam_torque(&self, j: usize, p: f64, q: f64, qd: f64) -> f64 {
        let pam = &self.pams[j];
        pam.torque_with(&self.tondu_lopez[j], p, q).torque + pam.friction(p, qd).torque
    }

    /// The pressure (MPa, in `[0, P_max]`) whose torque at `q`, `qd` is `tau` (see the module docs).
    pub fn pressure_for(&self, j: usize, tau: f64, q: f64, qd: f64) -> f64 {
        let (passive, gain) = self.affine_torque(j, q, qd);
        if !(gain > MIN_PRESSURE_GAIN) {
            return 0.0;
        }
        let p = (tau - passive) / gain;
        if p > 0.0 { p.min(self.pams[j].p_max) } else { 0.0 }
    }

    /// `(tau_j(0), c_j)`: joint `j`'s torque at 0 MPa and its slope in the pressure, from one
    /// evaluation inside the pressure range (where the torque is affine in the pressure and
    /// its analytic slope is exact).
    fn affine_torque(&self, j: usize, q: f64, qd: f64) -> (f64, f64) {
        let pam = &self.pams[j];
        let mid = 0.5 * pam.p_max;
        let (t, f) = (pam.torque_with(&self.tondu_lopez[j], mid, q), pam.friction(mid, qd));
        let gain = t.d_pressure + f.d_pressure;
        (t.torque + f.torque - mid * gain, gain)
    }

    /// The compensating pressures at the measured state.
    pub fn pressures(&self, q: &Vector2<f64>, qd: &Vector2<f64>, qdd: &Vector2<f64>) -> Vector2<f64> {
        let tau = self.link_torque(q, qd, qdd);
        Vector2::new(self.pressure_for(0, tau[0], q[0], qd[0]), self.pressure_for(1, tau[1], q[1], qd[1]))
    }
}

/// The joint accelerations from the measured velocities (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AccelerationEstimate {
    previous: Option<(f64, Vector2<f64>)>,
    qdd: Vector2<f64>,
}

impl AccelerationEstimate {
    /// Take the velocities `qd` measured at `t` (s); returns the estimate. The first sample
    /// (and a repeated time) keeps the previous estimate (0 at the start).
    pub fn update(&mut self, t: f64, qd: &Vector2<f64>) -> Vector2<f64> {
        if let Some((t0, qd0)) = self.previous {
            let h = t - t0;
            if h > 0.0 {
                self.qdd += ((qd - qd0) / h - self.qdd) * (h / (ACCELERATION_FILTER_S + h));
            }
        }
        self.previous = Some((t, *qd));
        self.qdd
    }

    pub fn value(&self) -> &Vector2<f64> {
        &self.qdd
    }
}

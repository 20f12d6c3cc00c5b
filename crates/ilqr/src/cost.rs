//! The cost family (effort, command rate, state tracking, a smooth joint-range penalty, a terminal
//! weight) and its quadratic expansion per knot.
//!
//! ```text
//! running  = dt [ 1/2 (u-u_ref)' R (u-u_ref) + 1/2 du' Rd du + 1/2 (x-x_ref)' Q (x-x_ref)
//!                 + 1/2 W sum_j (s sp((x_min_j - x_j)/s))^2 + (s sp((x_j - x_max_j)/s))^2 ]
//! terminal = 1/2 (x_N - x_target)' Qf (x_N - x_target),      du = (u - u_prev) / dt
//! ```
//! `u_prev` is read from the state (the model says where); the Hessians are exact.

use nalgebra::{SMatrix, SVector};

use crate::smooth::{sigmoid, softplus};
use crate::Error;

/// Second-order expansion of the running cost at one knot (already multiplied by `dt`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostExpansion<const NX: usize, const NU: usize> {
    pub l: f64,
    pub l_x: SVector<f64, NX>,
    pub l_u: SVector<f64, NU>,
    pub l_xx: SMatrix<f64, NX, NX>,
    pub l_ux: SMatrix<f64, NU, NX>,
    pub l_uu: SMatrix<f64, NU, NU>,
}

impl<const NX: usize, const NU: usize> Default for CostExpansion<NX, NU> {
    fn default() -> Self {
        Self {
            l: 0.0,
            l_x: SVector::zeros(),
            l_u: SVector::zeros(),
            l_xx: SMatrix::zeros(),
            l_ux: SMatrix::zeros(),
            l_uu: SMatrix::zeros(),
        }
    }
}

/// Second-order expansion of the terminal cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerminalExpansion<const NX: usize> {
    pub l: f64,
    pub l_x: SVector<f64, NX>,
    pub l_xx: SMatrix<f64, NX, NX>,
}

impl<const NX: usize> Default for TerminalExpansion<NX> {
    fn default() -> Self {
        Self { l: 0.0, l_x: SVector::zeros(), l_xx: SMatrix::zeros() }
    }
}

/// A stage-additive cost: the solver needs values and expansions, nothing else.
pub trait Cost<const NX: usize, const NU: usize>: Send + Sync {
    fn running(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>, dt: f64) -> f64;
    fn running_expansion(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>, dt: f64) -> CostExpansion<NX, NU>;
    /// [`Cost::running_expansion`] into `out`, returning exactly [`Cost::running`]'s value;
    /// a cost whose expansion already carries that value overrides it to skip the second
    /// evaluation (the solver's trial steps call this).
    fn running_with_expansion(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>, dt: f64, out: &mut CostExpansion<NX, NU>) -> f64 {
        *out = self.running_expansion(x, u, dt);
        self.running(x, u, dt)
    }
    fn terminal(&self, x: &SVector<f64, NX>) -> f64;
    fn terminal_expansion(&self, x: &SVector<f64, NX>) -> TerminalExpansion<NX>;
}

/// Weights and references of [`QuadraticCost`]; the defaults switch every term off except
/// the joint-range constants, which only act where `x_min`/`x_max` are finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostWeights<const NX: usize, const NU: usize> {
    pub r: SMatrix<f64, NU, NU>,
    pub rd: SMatrix<f64, NU, NU>,
    pub q: SMatrix<f64, NX, NX>,
    pub qf: SMatrix<f64, NX, NX>,
    pub x_target: SVector<f64, NX>,
    pub x_ref: SVector<f64, NX>,
    pub u_ref: SVector<f64, NU>,
    pub x_min: SVector<f64, NX>,
    pub x_max: SVector<f64, NX>,
    pub limit_weight: f64,
    pub limit_width: f64,
}

impl<const NX: usize, const NU: usize> Default for CostWeights<NX, NU> {
    fn default() -> Self {
        Self {
            r: SMatrix::zeros(),
            rd: SMatrix::zeros(),
            q: SMatrix::zeros(),
            qf: SMatrix::zeros(),
            x_target: SVector::zeros(),
            x_ref: SVector::zeros(),
            u_ref: SVector::zeros(),
            x_min: SVector::repeat(f64::NEG_INFINITY),
            x_max: SVector::repeat(f64::INFINITY),
            limit_weight: 1e4,
            limit_width: 0.02,
        }
    }
}

/// The quadratic cost family, validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadraticCost<const NX: usize, const NU: usize> {
    w: CostWeights<NX, NU>,
    /// Where the state carries `u_prev` (None: no command-rate term allowed).
    previous_control: Option<usize>,
    /// State entries with a finite `x_min` or `x_max`, first `n_limited` of them.
    limited: [usize; NX],
    n_limited: usize,
}

fn check_weight<const R: usize>(m: &SMatrix<f64, R, R>, name: &'static str) -> Result<(), Error> {
    if !m.iter().all(|v| v.is_finite()) {
        return Err(Error::NonFinite { name });
    }
    let scale = m.amax().max(1.0);
    if (m - m.transpose()).amax() > 1e-12 * scale {
        return Err(Error::Invalid { name, reason: "must be symmetric".into() });
    }
    // PSD up to rounding: the Cholesky of m + 1e-12 scale I exists.
    let shifted = m + SMatrix::<f64, R, R>::identity() * (1e-12 * scale);
    if shifted.cholesky().is_none() {
        return Err(Error::Invalid { name, reason: "must be positive semi-definite".into() });
    }
    Ok(())
}

fn check_finite<const R: usize>(v: &SVector<f64, R>, name: &'static str) -> Result<(), Error> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFinite { name })
    }
}

impl<const NX: usize, const NU: usize> QuadraticCost<NX, NU> {
    /// `previous_control`: the model's [`crate::Dynamics::previous_control_offset`].
    pub fn new(w: CostWeights<NX, NU>, previous_control: Option<usize>) -> Result<Self, Error> {
        check_weight(&w.r, "R")?;
        check_weight(&w.rd, "Rd")?;
        check_weight(&w.q, "Q")?;
        check_weight(&w.qf, "Qf")?;
        check_finite(&w.x_target, "x_target")?;
        check_finite(&w.x_ref, "x_ref")?;
        check_finite(&w.u_ref, "u_ref")?;
        if w.x_min.iter().any(|v| v.is_nan() || *v == f64::INFINITY) {
            return Err(Error::Invalid { name: "x_min", reason: "entries must be finite or -inf".into() });
        }
        if w.x_max.iter().any(|v| v.is_nan() || *v == f64::NEG_INFINITY) {
            return Err(Error::Invalid { name: "x_max", reason: "entries must be finite or +inf".into() });
        }
        if let Some(j) = (0..NX).find(|&j| w.x_min[j] > w.x_max[j]) {
            return Err(Error::Invalid { name: "x_min", reason: format!("x_min[{j}] exceeds x_max[{j}]") });
        }
        if !(w.limit_weight.is_finite() && w.limit_weight >= 0.0) {
            return Err(Error::Invalid { name: "limit_weight", reason: format!("must be finite and >= 0, got {}", w.limit_weight) });
        }
        if !(w.limit_width.is_finite() && w.limit_width > 0.0) {
            return Err(Error::NotPositive { name: "limit_width", value: w.limit_width });
        }
        match previous_control {
            None if w.rd.amax() > 0.0 => {
                return Err(Error::Invalid {
                    name: "Rd",
                    reason: "a command-rate cost needs a model whose state carries the previous command (ArmPam)".into(),
                })
            }
            Some(off) if off + NU > NX => {
                return Err(Error::Invalid { name: "previous_control", reason: format!("offset {off} + {NU} exceeds the state size {NX}") })
            }
            _ => {}
        }
        let mut limited = [0; NX];
        let mut n_limited = 0;
        for j in (0..NX).filter(|&j| w.x_min[j].is_finite() || w.x_max[j].is_finite()) {
            limited[n_limited] = j;
            n_limited += 1;
        }
        Ok(Self { w, previous_control, limited, n_limited })
    }

    fn limited(&self) -> &[usize] {
        &self.limited[..self.n_limited]
    }

    pub fn weights(&self) -> &CostWeights<NX, NU> {
        &self.w
    }

    /// The expansion, written in place into `e` (it is large: no temporary to copy). Always
    /// inlined, so that it compiles into the solver's AVX2 build.
    #[inline(always)]
    fn expand_into(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>, dt: f64, e: &mut CostExpansion<NX, NU>) {
        let w = &self.w;
        let du = u - w.u_ref;
        let dx = x - w.x_ref;
        let rate = self.rate(x, u, dt);
        let (r_du, rd_rate, q_dx) = (w.r * du, w.rd * rate, w.q * dx);
        // Summed in `running`'s order, so that `l` is bit for bit the value `running` gives.
        let mut l = 0.5 * (du.dot(&r_du) + rate.dot(&rd_rate) + dx.dot(&q_dx));
        *e = CostExpansion {
            l: 0.0,
            l_x: q_dx * dt,
            l_u: r_du * dt,
            l_xx: w.q * dt,
            l_ux: SMatrix::zeros(),
            l_uu: w.r * dt,
        };
        for &j in self.limited() {
            let (lj, g, h) = self.range_term(j, x[j]);
            l += lj;
            e.l_x[j] += dt * g;
            e.l_xx[(j, j)] += dt * h;
        }
        e.l = dt * l;
        if let Some(off) = self.previous_control {
            // dt * 1/2 rate' Rd rate with rate = (u - x[off..]) / dt.
            let g = rd_rate;
            e.l_u += g;
            let mut lx_prev = e.l_x.fixed_rows_mut::<NU>(off);
            lx_prev -= g;
            e.l_uu += w.rd / dt;
            let mut lxx_prev = e.l_xx.fixed_view_mut::<NU, NU>(off, off);
            lxx_prev += w.rd / dt;
            let mut lux_prev = e.l_ux.fixed_columns_mut::<NU>(off);
            lux_prev -= w.rd / dt;
        }
    }


    fn rate(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>, dt: f64) -> SVector<f64, NU> {
        match self.previous_control {
            Some(off) => (u - x.fixed_rows::<NU>(off)) / dt,
            None => SVector::zeros(),
        }
    }

    /// `(penalty, gradient, curvature)` of the joint-range term for state entry `j` (no dt).
    fn range_term(&self, j: usize, xj: f64) -> (f64, f64, f64) {
        let (w, s) = (self.w.limit_weight, self.w.limit_width);
        let mut out = (0.0, 0.0, 0.0);
        // Lower bound: z = (x_min - x) / s; upper bound: z = (x - x_max) / s.
        for (bound, sign) in [(self.w.x_min[j], -1.0), (self.w.x_max[j], 1.0)] {
            if !bound.is_finite() {
                continue;
            }
            let z = sign * (xj - bound) / s;
            let (sp, sg) = (softplus(z), sigmoid(z));
            out.0 += 0.5 * w * (s * sp).powi(2);
            out.1 += sign * w * s * sp * sg;
            out.2 += w * (sg * sg + sp * sg * (1.0 - sg));
        }
        out
    }
}

impl<const NX: usize, const NU: usize> Cost<NX, NU> for QuadraticCost<NX, NU> {
    #[inline]
    fn running(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>, dt: f64) -> f64 {
        let du = u - self.w.u_ref;
        let dx = x - self.w.x_ref;
        let rate = self.rate(x, u, dt);
        let mut l = 0.5 * (du.dot(&(self.w.r * du)) + rate.dot(&(self.w.rd * rate)) + dx.dot(&(self.w.q * dx)));
        for &j in self.limited() {
            l += self.range_term(j, x[j]).0;
        }
        dt * l
    }

    #[inline]
    fn running_expansion(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>, dt: f64) -> CostExpansion<NX, NU> {
        let mut e = CostExpansion::default();
        self.expand_into(x, u, dt, &mut e);
        e
    }

    #[inline]
    fn running_with_expansion(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>, dt: f64, out: &mut CostExpansion<NX, NU>) -> f64 {
        self.expand_into(x, u, dt, out);
        out.l
    }

    fn terminal(&self, x: &SVector<f64, NX>) -> f64 {
        let dx = x - self.w.x_target;
        0.5 * dx.dot(&(self.w.qf * dx))
    }

    fn terminal_expansion(&self, x: &SVector<f64, NX>) -> TerminalExpansion<NX> {
        let dx = x - self.w.x_target;
        TerminalExpansion { l: self.terminal(x), l_x: self.w.qf * dx, l_xx: self.w.qf }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Vector2};

    fn throw_like() -> QuadraticCost<8, 2> {
        let mut w = CostWeights::<8, 2>::default();
        w.r = Matrix2::identity() * 2.0;
        w.rd = Matrix2::identity() * 2.0;
        w.q = SMatrix::<f64, 8, 8>::identity() * 0.3;
        w.qf = SMatrix::<f64, 8, 8>::from_diagonal(&SVector::<f64, 8>::from([2e4, 2e4, 2e3, 2e3, 0.0, 0.0, 0.0, 0.0]));
        w.x_min[0] = -1.2;
        w.x_min[1] = 0.1;
        w.x_max[0] = 2.6;
        w.x_max[1] = 2.4;
        w.u_ref = Vector2::new(0.1, 0.2);
        QuadraticCost::new(w, Some(6)).unwrap()
    }

    fn sample_x(i: usize) -> SVector<f64, 8> {
        let t = i as f64;
        SVector::<f64, 8>::from([
            -1.3 + 0.37 * t, // crosses the shoulder's lower limit
            0.05 + 0.6 * t,  // and the elbow's
            (0.9 * t).sin() * 4.0,
            (1.3 * t).cos() * 5.0,
            0.1 * t,
            0.4,
            0.2 + 0.05 * t,
            0.7 - 0.1 * t,
        ])
    }

    #[test]
    fn expansion_matches_finite_differences() {
        let c = throw_like();
        let dt = 1e-3;
        let h = 1e-6;
        for i in 0..6 {
            let x = sample_x(i);
            let u = Vector2::new(0.3 + 0.05 * i as f64, 0.6 - 0.07 * i as f64);
            let e = c.running_expansion(&x, &u, dt);
            // Differences of a cost of size |l| carry rounding ~1e-16 |l| / h: compare each
            // entry at 1e-6 of its size, or of a thousandth of the expansion's scale.
            let g_scale = 1e-3 * e.l_x.amax().max(e.l_u.amax());
            let h_scale = 1e-3 * e.l_xx.amax().max(e.l_uu.amax());
            for j in 0..8 {
                let mut xp = x;
                xp[j] += h;
                let mut xm = x;
                xm[j] -= h;
                let g = (c.running(&xp, &u, dt) - c.running(&xm, &u, dt)) / (2.0 * h);
                assert!((g - e.l_x[j]).abs() <= 1e-6 * g.abs().max(g_scale), "l_x[{j}] {g} vs {}", e.l_x[j]);
                let ep = c.running_expansion(&xp, &u, dt);
                let em = c.running_expansion(&xm, &u, dt);
                let col = (ep.l_x - em.l_x) / (2.0 * h);
                for r in 0..8 {
                    assert!((col[r] - e.l_xx[(r, j)]).abs() <= 1e-6 * col[r].abs().max(h_scale), "l_xx[{r},{j}]");
                }
                let cu = (ep.l_u - em.l_u) / (2.0 * h);
                for r in 0..2 {
                    assert!((cu[r] - e.l_ux[(r, j)]).abs() <= 1e-6 * cu[r].abs().max(h_scale), "l_ux[{r},{j}]");
                }
            }
            for j in 0..2 {
                let mut up = u;
                up[j] += h;
                let mut um = u;
                um[j] -= h;
                let g = (c.running(&x, &up, dt) - c.running(&x, &um, dt)) / (2.0 * h);
                assert!((g - e.l_u[j]).abs() <= 1e-6 * g.abs().max(g_scale), "l_u[{j}]");
                let col = (c.running_expansion(&x, &up, dt).l_u - c.running_expansion(&x, &um, dt).l_u) / (2.0 * h);
                for r in 0..2 {
                    assert!((col[r] - e.l_uu[(r, j)]).abs() <= 1e-6 * col[r].abs().max(h_scale), "l_uu[{r},{j}]");
                }
            }
        }
    }

    #[test]
    fn the_expansion_carries_the_running_cost_bit_for_bit() {
        // The solver's full-step trials take their cost from the expansion: it must be the
        // value `running` gives, or a reused expansion would shift the line search.
        let c = throw_like();
        for i in 0..6 {
            let (x, u) = (sample_x(i), Vector2::new(0.3 - 0.2 * i as f64, 0.5 + 0.1 * i as f64));
            let mut e = CostExpansion::default();
            let l = c.running_with_expansion(&x, &u, 1e-3, &mut e);
            assert_eq!(l.to_bits(), c.running(&x, &u, 1e-3).to_bits());
            assert_eq!(e, c.running_expansion(&x, &u, 1e-3));
        }
    }

    #[test]
    fn range_term_is_off_inside_and_grows_outside() {
        let c = throw_like();
        let inside = SVector::<f64, 8>::from([0.5, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let mut past = inside;
        past[1] = 0.0; // 0.1 rad past the elbow's straight limit
        let (l_in, l_out) = (c.range_term(1, inside[1]).0, c.range_term(1, past[1]).0);
        assert!(l_in < 1e-8, "{l_in}");
        assert!((l_out - 0.5 * 1e4 * 0.1f64.powi(2)).abs() < 0.5, "{l_out}");
    }

    #[test]
    fn rate_cost_needs_a_previous_command_in_the_state() {
        let mut w = CostWeights::<4, 2>::default();
        w.rd = Matrix2::identity();
        assert!(matches!(QuadraticCost::new(w, None), Err(Error::Invalid { name: "Rd", .. })));
    }

    #[test]
    fn rejects_indefinite_and_asymmetric_weights() {
        let mut w = CostWeights::<2, 1>::default();
        w.q = Matrix2::new(1.0, 0.0, 0.0, -1.0);
        assert!(matches!(QuadraticCost::new(w, None), Err(Error::Invalid { name: "Q", .. })));
        let mut w = CostWeights::<2, 1>::default();
        w.qf = Matrix2::new(1.0, 0.5, 0.0, 1.0);
        assert!(matches!(QuadraticCost::new(w, None), Err(Error::Invalid { name: "Qf", .. })));
    }
}

//! Box-constrained QP by projected Newton (Tassa, Mansard & Todorov 2014, Alg. 3):
//! `min 1/2 x' H x + g' x  s.t.  lower <= x <= upper`.
//!
//! The feedback gains of control-limited DDP live on the free set only, so the solution
//! carries the Cholesky factor of `H` restricted to it.

use nalgebra::{Cholesky, Const, SMatrix, SVector};

/// Solution with the free set and the factor of `H_ff` (identity on clamped rows).
#[derive(Debug, Clone)]
pub struct BoxQpSolution<const N: usize> {
    pub x: SVector<f64, N>,
    pub free: [bool; N],
    factor: Cholesky<f64, Const<N>>,
}

impl<const N: usize> BoxQpSolution<N> {
    /// `H_ff^-1 B_f` on the free rows, zero on the clamped rows.
    #[inline(always)]
    pub fn solve_free<const C: usize>(&self, b: &SMatrix<f64, N, C>) -> SMatrix<f64, N, C> {
        self.factor.solve(&mask_rows(b, &self.free))
    }
}

const MAX_ITER: usize = 100;
const MIN_GRAD: f64 = 1e-13;
const MIN_REL_IMPROVE: f64 = 1e-12;
const ARMIJO: f64 = 0.1;
const STEP_DECREASE: f64 = 0.6;
const MIN_STEP: f64 = 1e-22;

fn mask_rows<const N: usize, const C: usize>(b: &SMatrix<f64, N, C>, free: &[bool; N]) -> SMatrix<f64, N, C> {
    let mut out = *b;
    for (i, &f) in free.iter().enumerate() {
        if !f {
            out.row_mut(i).fill(0.0);
        }
    }
    out
}

/// `H` on the free block, identity on clamped rows/columns: its Cholesky is that of `H_ff`.
fn free_factor<const N: usize>(h: &SMatrix<f64, N, N>, free: &[bool; N]) -> Option<Cholesky<f64, Const<N>>> {
    let mut m = *h;
    for i in 0..N {
        for j in 0..N {
            if !(free[i] && free[j]) {
                m[(i, j)] = if i == j { 1.0 } else { 0.0 };
            }
        }
    }
    Cholesky::new(m)
}

fn clamped_set<const N: usize>(x: &SVector<f64, N>, grad: &SVector<f64, N>, lower: &SVector<f64, N>, upper: &SVector<f64, N>) -> [bool; N] {
    let mut free = [true; N];
    for i in 0..N {
        free[i] = !((x[i] <= lower[i] && grad[i] > 0.0) || (x[i] >= upper[i] && grad[i] < 0.0));
    }
    free
}

/// Solve the box QP from the warm start `x0`. `None` if `H_ff` is not positive definite
/// (the caller raises its regularisation).
#[inline(always)]
pub fn box_qp<const N: usize>(
    h: &SMatrix<f64, N, N>,
    g: &SVector<f64, N>,
    lower: &SVector<f64, N>,
    upper: &SVector<f64, N>,
    x0: &SVector<f64, N>,
) -> Option<BoxQpSolution<N>> {
    // The common case first: when the unconstrained Newton point is strictly inside the box it
    // is the QP's solution, with every dimension free and the full factor.
    let full = Cholesky::new(*h);
    if let Some(factor) = &full {
        let x = -factor.solve(g);
        if (0..N).all(|i| x[i] > lower[i] && x[i] < upper[i]) {
            return Some(BoxQpSolution { x, free: [true; N], factor: factor.clone() });
        }
    }
    // The latest factor and its free set: the final free set is usually the last
    // iteration's, whose factor is then reused (the same matrix, so the same factor).
    let mut last: Option<([bool; N], Cholesky<f64, Const<N>>)> = None;
    let clamp = |x: &SVector<f64, N>| x.zip_zip_map(lower, upper, |v, lo, hi| v.clamp(lo, hi));
    let value = |x: &SVector<f64, N>| x.dot(g) + 0.5 * x.dot(&(h * x));
    let mut x = clamp(&x0.map(|v| if v.is_finite() { v } else { 0.0 }));
    let mut v = value(&x);
    let grad_scale = 1.0 + g.amax();
    for _ in 0..MAX_ITER {
        let grad = g + h * x;
        let free = clamped_set(&x, &grad, lower, upper);
        if !free.iter().any(|&f| f) {
            break;
        }
        let factor = free_factor(h, &free)?;
        let grad_free = mask_rows(&grad, &free);
        // Newton direction on the free set (zero on the clamped set).
        let search = -factor.solve(&grad_free);
        last = Some((free, factor));
        if grad_free.norm() < MIN_GRAD * grad_scale {
            break;
        }
        let sdotg = search.dot(&grad);
        if sdotg >= 0.0 {
            break;
        }
        let mut step = 1.0;
        let (mut xc, mut vc) = (x, v);
        let mut accepted = false;
        while step >= MIN_STEP {
            xc = clamp(&(x + search * step));
            vc = value(&xc);
            if (vc - v) / (step * sdotg) >= ARMIJO {
                accepted = true;
                break;
            }
            step *= STEP_DECREASE;
        }
        if !accepted {
            break;
        }
        let improvement = v - vc;
        x = xc;
        v = vc;
        if improvement <= MIN_REL_IMPROVE * (v.abs() + 1e-300) {
            break;
        }
    }
    // Feedback lives on the dimensions strictly inside their bounds. A dimension resting on a
    // bound with zero gradient (degenerate) gets no feedback either: feedback there would be
    // clipped by the bound in the rollout, breaking the local model the line search trusts.
    let mut free = [true; N];
    for i in 0..N {
        free[i] = x[i] > lower[i] && x[i] < upper[i];
    }
    let factor = match (last, full) {
        (Some((f, factor)), _) if f == free => factor,
        (_, Some(factor)) if free.iter().all(|&f| f) => factor,
        _ => free_factor(h, &free)?,
    };
    Some(BoxQpSolution { x, free, factor })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Vector2};

    #[test]
    fn unbounded_gives_the_newton_step() {
        let h = Matrix2::new(4.0, 1.0, 1.0, 3.0);
        let g = Vector2::new(1.0, -2.0);
        let inf = Vector2::repeat(f64::INFINITY);
        let s = box_qp(&h, &g, &-inf, &inf, &Vector2::new(5.0, 5.0)).unwrap();
        let exact = -h.cholesky().unwrap().solve(&g);
        assert!((s.x - exact).amax() < 1e-14);
        assert_eq!(s.free, [true, true]);
    }

    #[test]
    fn satisfies_kkt_with_active_bounds() {
        let h = Matrix2::new(2.0, -0.3, -0.3, 1.0);
        let g = Vector2::new(-10.0, 0.5);
        let (lo, hi) = (Vector2::new(-1.0, -0.5), Vector2::new(1.0, 0.5));
        let s = box_qp(&h, &g, &lo, &hi, &Vector2::zeros()).unwrap();
        let grad = g + h * s.x;
        for i in 0..2 {
            // Projected gradient vanishes: zero where free, pushing outward where clamped.
            if s.free[i] {
                assert!(grad[i].abs() < 1e-10, "{grad}");
            } else if s.x[i] <= lo[i] {
                assert!(grad[i] > 0.0);
            } else {
                assert!(s.x[i] >= hi[i] && grad[i] < 0.0);
            }
            assert!(s.x[i] >= lo[i] && s.x[i] <= hi[i]);
        }
        // x1 rests on its upper limit; x2 is interior at -(g2 + h21 x1) = -0.2.
        assert_eq!(s.free, [false, true]);
        assert!((s.x - Vector2::new(1.0, -0.2)).amax() < 1e-12);
    }

    #[test]
    fn indefinite_free_block_is_reported() {
        let h = Matrix2::new(1.0, 0.0, 0.0, -1.0);
        let inf = Vector2::repeat(f64::INFINITY);
        assert!(box_qp(&h, &Vector2::new(1.0, 1.0), &-inf, &inf, &Vector2::zeros()).is_none());
    }
}

//! Semi-implicit (symplectic) Euler for second-order mechanics, and its chain rule.
//!
//! `v' = v + dt a;  q' = q + dt v'` (semi-implicit Euler), the scheme of crocoddyl's
//! `IntegratedActionModelEuler`, so results compare one to one. The mechanical state sits
//! at `x[0..2] = q`, `x[2..4] = v`; any further states (pressures) are the model's own.

use nalgebra::{SMatrix, SVector, Vector2};

/// Next `(q, v)` from the acceleration `a` at the current state.
#[inline]
pub fn semi_implicit_euler(q: &Vector2<f64>, v: &Vector2<f64>, a: &Vector2<f64>, dt: f64) -> (Vector2<f64>, Vector2<f64>) {
    let v_next = v + a * dt;
    (q + v_next * dt, v_next)
}

/// Rows 0..4 of `f_x` and `f_u` (the `(q', v')` rows) from `a_x = da/dx`, `a_u = da/du`.
#[inline]
pub fn semi_implicit_euler_jacobian<const NX: usize, const NU: usize>(
    a_x: &SMatrix<f64, 2, NX>,
    a_u: &SMatrix<f64, 2, NU>,
    dt: f64,
) -> (SMatrix<f64, 4, NX>, SMatrix<f64, 4, NU>) {
    // dv'/dx = E_v + dt a_x;  dq'/dx = E_q + dt dv'/dx.
    let mut dv_dx = a_x * dt;
    dv_dx[(0, 2)] += 1.0;
    dv_dx[(1, 3)] += 1.0;
    let mut dq_dx = dv_dx * dt;
    dq_dx[(0, 0)] += 1.0;
    dq_dx[(1, 1)] += 1.0;
    let dv_du = a_u * dt;
    let dq_du = dv_du * dt;

    let mut f_x = SMatrix::<f64, 4, NX>::zeros();
    f_x.fixed_rows_mut::<2>(0).copy_from(&dq_dx);
    f_x.fixed_rows_mut::<2>(2).copy_from(&dv_dx);
    let mut f_u = SMatrix::<f64, 4, NU>::zeros();
    f_u.fixed_rows_mut::<2>(0).copy_from(&dq_du);
    f_u.fixed_rows_mut::<2>(2).copy_from(&dv_du);
    (f_x, f_u)
}

/// Split a mechanical state `[q1, q2, v1, v2, ..]` into `(q, v)`.
#[inline]
pub fn positions_velocities<const NX: usize>(x: &SVector<f64, NX>) -> (Vector2<f64>, Vector2<f64>) {
    (Vector2::new(x[0], x[1]), Vector2::new(x[2], x[3]))
}

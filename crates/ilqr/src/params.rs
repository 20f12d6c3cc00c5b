//! The parameter tables: each model's parameters listed once (name, value, doc), in the
//! order its constructor takes them, so that an interface shows, copies and prints them
//! generically instead of one accessor per field.

use std::fmt;

use crate::{MuscleArm, PamParams, TwoLinkArm};

/// A parameter's value, by shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    Scalar(f64),
    /// One per joint (shoulder, elbow).
    Pair([f64; 2]),
    /// One per muscle.
    Muscles([f64; 6]),
    /// `[joint][muscle]`.
    MomentArms([[f64; 6]; 2]),
}

/// As a Python literal: a scalar, a `(shoulder, elbow)` tuple, a list of muscles' values.
impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Scalar(v) => write!(f, "{v:?}"),
            Value::Pair([a, b]) => write!(f, "({a:?}, {b:?})"),
            Value::Muscles(v) => write!(f, "{v:?}"),
            Value::MomentArms(m) => write!(f, "{m:?}"),
        }
    }
}

/// One parameter of `P`: its name, how to read it, what it is.
pub struct Field<P> {
    pub name: &'static str,
    pub get: fn(&P) -> Value,
    pub doc: &'static str,
}

/// A type whose parameters are listed in [`Fields::FIELDS`], in its constructor's order.
pub trait Fields: Sized + 'static {
    const FIELDS: &'static [Field<Self>];

    /// The values in the table's order.
    fn values(&self) -> impl Iterator<Item = Value> + '_ {
        Self::FIELDS.iter().map(move |f| (f.get)(self))
    }

    /// `name=value, ...` in the table's order (the body of a constructor call).
    fn keywords(&self) -> String {
        Self::FIELDS.iter().map(|f| format!("{}={}", f.name, (f.get)(self))).collect::<Vec<_>>().join(", ")
    }
}

macro_rules! field {
    ($name:literal, $doc:literal, $kind:ident |$p:ident| $get:expr) => {
        Field { name: $name, get: |$p| Value::$kind($get), doc: $doc }
    };
}

impl Fields for TwoLinkArm {
    const FIELDS: &'static [Field<Self>] = &[
        field!("masses", "Link masses (kg).", Pair |a| a.params().masses),
        field!("lengths", "Link lengths (m).", Pair |a| a.params().lengths),
        field!("coms", "COM distances from the proximal joints (m).", Pair |a| a.params().coms),
        field!("inertias", "Link inertias about their COMs (kg m^2).", Pair |a| a.params().inertias),
        field!("gravity", "Gravity (m/s^2).", Scalar |a| a.params().gravity),
        field!("damping", "Joint viscous damping (N m s/rad).", Pair |a| a.params().damping),
    ];
}

impl Fields for PamParams {
    const FIELDS: &'static [Field<Self>] = &[
        field!("alpha0", "Braid angle at rest (rad).", Scalar |p| p.alpha0),
        field!("k", "Tondu-Lopez contraction correction.", Scalar |p| p.k),
        field!("l0", "Rest length (m).", Scalar |p| p.l0),
        field!("r0", "Rest radius (m).", Scalar |p| p.r0),
        field!("rp", "Pulley radius (m).", Scalar |p| p.rp),
        field!("q0", "Joint angle at which the contraction is eps0 (rad).", Scalar |p| p.q0),
        field!("eps0", "Contraction at q0.", Scalar |p| p.eps0),
        field!("eps_max", "Upper contraction limit.", Scalar |p| p.eps_max),
        field!("p_max", "Hard pressure limit (MPa); the lower limit is 0.", Scalar |p| p.p_max),
        field!("tc_rise", "Pressure time constant while rising (s).", Scalar |p| p.tc_rise),
        field!("tc_fall", "Pressure time constant otherwise (s).", Scalar |p| p.tc_fall),
        field!("kappa", "Steepness of the time-constant switch (1/MPa).", Scalar |p| p.kappa),
        field!("slack_width", "Width of the smooth max on the shape factor.", Scalar |p| p.slack_width),
        field!("force_gain", "Multiplier on the Tondu-Lopez force.", Scalar |p| p.force_gain),
        field!("passive_stiffness", "Bladder stiffness (N per unit contraction).", Scalar |p| p.passive_stiffness),
        field!("passive_contraction", "Contraction at which the bladder is unstretched.", Scalar |p| p.passive_contraction),
        field!("passive_width", "Width of the bladder force's onset (contraction).", Scalar |p| p.passive_width),
        field!("braid_friction", "Braid dry friction, a fraction of the end-cap force.", Scalar |p| p.braid_friction),
        field!("joint_coulomb", "Joint Coulomb friction (N m).", Scalar |p| p.joint_coulomb),
        field!("joint_viscous", "Joint viscous friction (N m s/rad).", Scalar |p| p.joint_viscous),
        field!("friction_velocity", "Speed over which the dry friction's sign change is smoothed (rad/s).", Scalar |p| p.friction_velocity),
    ];
}

impl Fields for MuscleArm {
    const FIELDS: &'static [Field<Self>] = &[
        field!("f_max", "Maximal isometric forces (N).", Muscles |m| m.muscles().f_max),
        field!("optimal_lengths", "Optimal fascicle lengths (m).", Muscles |m| m.muscles().optimal_lengths),
        field!("moment_arms", "Moment arms (m), (joint, muscle).", MomentArms |m| m.muscles().moment_arms),
        field!("optimal_angles", "Joint angles at the optimal lengths (rad).", Pair |m| m.muscles().optimal_angles),
        field!("passive_stretch", "Scale of the parallel stretch element.", Scalar |m| m.muscles().passive_stretch),
        field!("t_act", "Activation time constant (s).", Scalar |m| m.muscles().activation.t_act),
        field!("t_deact", "Deactivation time constant (s).", Scalar |m| m.muscles().activation.t_deact),
        field!("activation_steepness", "Steepness of the activation switch.", Scalar |m| m.muscles().activation.steepness),
        field!("torque_gain", "Gain on the muscle torques, per joint.", Pair |m| m.torque_gain()),
        field!("max_shortening_velocity", "Shortening velocity (L0/s) at which the force-velocity curve reaches 0.", Scalar |m| m.muscles().max_shortening_velocity),
    ];
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::TwoLinkArmParams;

    fn names<P: Fields>() -> Vec<&'static str> {
        P::FIELDS.iter().map(|f| f.name).collect()
    }

    #[test]
    fn each_field_reads_its_own_value_in_constructor_order() {
        let v: Vec<f64> = (1..=21).map(|i| i as f64 / 64.0).collect();
        let p = PamParams {
            alpha0: v[0],
            k: v[1],
            l0: v[2],
            r0: v[3],
            rp: v[4],
            q0: v[5],
            eps0: v[6],
            eps_max: v[7],
            p_max: v[8],
            tc_rise: v[9],
            tc_fall: v[10],
            kappa: v[11],
            slack_width: v[12],
            force_gain: v[13],
            passive_stiffness: v[14],
            passive_contraction: v[15],
            passive_width: v[16],
            braid_friction: v[17],
            joint_coulomb: v[18],
            joint_viscous: v[19],
            friction_velocity: v[20],
        };
        assert_eq!(p.values().collect::<Vec<_>>(), v.iter().map(|&x| Value::Scalar(x)).collect::<Vec<_>>());
        let arm = TwoLinkArm::new(TwoLinkArmParams { masses: [1.0, 2.0], lengths: [3.0, 4.0], coms: [5.0, 6.0], inertias: [7.0, 8.0], gravity: 9.0, damping: [10.0, 11.0] }).unwrap();
        let pairs = [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0], [7.0, 8.0]].map(Value::Pair);
        assert_eq!(arm.values().collect::<Vec<_>>(), [&pairs[..], &[Value::Scalar(9.0), Value::Pair([10.0, 11.0])]].concat());
        assert_eq!(arm.keywords(), "masses=(1.0, 2.0), lengths=(3.0, 4.0), coms=(5.0, 6.0), inertias=(7.0, 8.0), gravity=9.0, damping=(10.0, 11.0)");
    }

    #[test]
    fn muscle_arm_table_is_its_constructors_keywords() {
        let expected = ["f_max", "optimal_lengths", "moment_arms", "optimal_angles", "passive_stretch", "t_act", "t_deact", "activation_steepness", "torque_gain", "max_shortening_velocity"];
        assert_eq!(names::<MuscleArm>(), expected);
        let m = MuscleArm::li_todorov();
        let values: Vec<_> = m.values().collect();
        assert_eq!(values[2], Value::MomentArms(m.muscles().moment_arms));
        assert_eq!(values[6], Value::Scalar(m.muscles().activation.t_deact));
        assert_eq!(values[8], Value::Pair(m.torque_gain()));
        for table in [names::<PamParams>(), names::<TwoLinkArm>(), names::<MuscleArm>()] {
            let mut unique = table.clone();
            unique.sort();
            unique.dedup();
            assert_eq!(unique.len(), table.len());
        }
    }
}

//! The run-time-sized front gives what the typed crates give, bit for bit, and names bad input.

use erased::problem::{problem, Spec};
use erased::{Array, Bank, BankFile, Model, PolicyItem};
use ilqr::testing::{coupled_double_integrators, default_arm_pam};
use ilqr::{Dynamics, Settings};
use lbc::testing::throw_bank;
use nalgebra::SVector;

fn arr(name: &'static str, shape: &[usize], data: &[f64]) -> Array {
    Array::new(name, shape.to_vec(), data.to_vec())
}

#[test]
fn a_step_through_the_enum_is_the_typed_step() {
    let m = default_arm_pam();
    let x = SVector::<f64, 8>::from_fn(|i, _| 0.1 * i as f64);
    let u = SVector::<f64, 2>::new(0.3, 0.5);
    let typed = m.step(&x, &u, 1e-3);
    let erased = Model::ArmPam(m).step(&Array::from_vector(&x), &Array::from_vector(&u), 1e-3).unwrap();
    assert_eq!(erased.shape, vec![8]);
    assert_eq!(erased.data, typed.as_slice());
}

#[test]
fn a_linear_model_takes_the_size_of_its_matrices_and_refuses_others() {
    let a = arr("A", &[2, 2], &[1.0, 0.1, 0.0, 1.0]);
    let b = arr("B", &[2, 1], &[0.0, 0.1]);
    assert_eq!(Model::linear(&a, &b).unwrap().sizes(), (2, 1));
    let err = Model::linear(&arr("A", &[3, 3], &[0.0; 9]), &arr("B", &[3, 1], &[0.0; 3])).unwrap_err();
    assert!(err.to_string().contains("(3, 1) is not supported"), "{err}");
    let err = Model::linear(&a, &arr("B", &[3, 1], &[0.0; 3])).unwrap_err();
    assert!(err.to_string().starts_with("B must have shape (2, nu)"), "{err}");
}

#[test]
fn a_bank_through_the_enum_blends_as_the_typed_bank_and_round_trips_its_file() {
    let typed = throw_bank(1.0);
    let model = Model::ArmPam(default_arm_pam());
    let items: Vec<PolicyItem> = (0..typed.len())
        .map(|i| {
            let p = &typed.policies()[i];
            PolicyItem {
                x: Array { name: "x".into(), ..Array::from_vectors(p.states()) },
                u: Array { name: "u".into(), ..Array::from_vectors(p.controls()) },
                feedback: Array { name: "K".into(), ..Array::from_matrices(p.feedback()) },
                v: arr("v", &[p.values().len()], p.values()),
                v_x: Array { name: "vx".into(), ..Array::from_vectors(p.value_gradients()) },
                v_xx: Array { name: "vxx".into(), ..Array::from_matrices(p.value_hessians()) },
                dt: p.dt(),
            }
        })
        .collect();
    let bank = Bank::build(&model, &items, 1.0).unwrap();
    let x = typed.policies()[0].states()[40];
    let w = [0.3, 0.7];
    let mut alphas = [0.0; 2];
    let want = typed.control(&x, 40, &w, &mut alphas).unwrap();
    let got = bank.control(&Array::from_vector(&x), 40, &arr("weights", &[2], &w)).unwrap();
    assert_eq!(got.data, want.as_slice());

    let bytes = bank.to_bytes("meta");
    let file = BankFile::parse(&bytes).unwrap();
    assert_eq!((file.sizes, file.meta.as_str(), file.n_policies()), ((8, 2), "meta", typed.len()));
    assert_eq!(file.bank(&model).unwrap(), bank);
    let err = file.bank(&Model::Arm(*default_arm_pam().arm())).unwrap_err();
    assert!(matches!(err, erased::Error::BankFile(_)), "{err}");
    let err = Bank::build(&Model::MuscleArm(ilqr::testing::default_muscle_arm()), &items, 1.0).unwrap_err();
    assert!(err.to_string().starts_with("blending supports"), "{err}");
}

#[test]
fn a_problem_through_the_enum_solves_as_the_typed_solver() {
    let model = coupled_double_integrators(0.01);
    let cost = [arr("R", &[], &[0.1]), arr("Qf", &[], &[100.0]), arr("x_target", &[4], &[1.0, 0.0, -1.0, 0.0])];
    let spec = Spec { horizon: 50, dt: 0.01, cost: &cost, u_min: None, u_max: None, noise_scale: None, noise_constant: None, settings: Settings::default() };
    let mut p = problem(&Model::Linear(erased::Linear::L42(model)), &spec).unwrap();
    p.load(&arr("x0", &[4], &[0.0; 4]), None, None).unwrap();
    p.run(false, 0).unwrap();
    let s = p.solution();

    let weights = ilqr::CostWeights { r: nalgebra::SMatrix::identity() * 0.1, qf: nalgebra::SMatrix::identity() * 100.0, x_target: SVector::from([1.0, 0.0, -1.0, 0.0]), ..Default::default() };
    let cost = ilqr::QuadraticCost::new(weights, model.previous_control_offset()).unwrap();
    let bounds = ilqr::ControlBounds::new(SVector::repeat(f64::NEG_INFINITY), SVector::repeat(f64::INFINITY)).unwrap();
    let mut solver = ilqr::Ilqr::new(model, cost, 50, 0.01, bounds, Settings::default()).unwrap();
    let want = solver.solve_from(&SVector::zeros(), None, None).unwrap();
    assert_eq!(s.cost, want.cost);
    assert_eq!(s.arrays[1].1, Array::from_vectors(&want.u));

    let bad = [arr("Q", &[3], &[1.0; 3])];
    let err = problem(&Model::Linear(erased::Linear::L42(model)), &Spec { cost: &bad, ..spec }).err().unwrap();
    assert_eq!(err.to_string(), "Q must be a scalar, shape (4,) or (4, 4), got (3,)");
}

#[test]
fn a_throw_set_up_names_what_is_missing_or_unknown() {
    let m = ilqr::testing::default_muscle_arm();
    let err = erased::throw::setup(wearer::Plant::Alone(m), m, m, erased::throw::Table(&[arr("onset", &[], &[3.0])])).err().unwrap();
    assert_eq!(err.to_string(), "x0 is required");
    let err = erased::throw::setup(wearer::Plant::Alone(m), m, m, erased::throw::Table(&[arr("onsets", &[], &[3.0])])).err().unwrap();
    assert_eq!(err.to_string(), "unknown set-up argument \"onsets\"");
}

#[test]
fn a_refinement_from_arrays_splits_each_row_and_names_a_bad_shape() {
    let coef: Vec<f64> = (0..48).map(|i| i as f64).collect();
    let r = erased::controller::refinement(&arr("refinement coef", &[2, 24], &coef), &arr("refinement intercept", &[2], &[0.5, 1.5]), 10.0, 5.0).unwrap();
    assert_eq!(r.models().len(), 2);
    assert_eq!(r.models()[1].onset[0], 24.0);
    assert_eq!(r.models()[1].recent[11], 47.0);
    assert_eq!(r.models()[1].intercept, 1.5);
    let err = erased::controller::refinement(&arr("refinement coef", &[2, 12], &coef[..24]), &arr("refinement intercept", &[2], &[0.5, 1.5]), 10.0, 5.0).unwrap_err();
    assert!(err.to_string().contains("refinement coef"), "{err}");
    let err = erased::controller::refinement(&arr("refinement coef", &[2, 24], &coef), &arr("refinement intercept", &[3], &[0.5, 1.5, 2.0]), 10.0, 5.0).unwrap_err();
    assert!(err.to_string().contains("refinement intercept"), "{err}");
    let err = erased::controller::refinement(&arr("refinement coef", &[2, 24], &coef), &arr("refinement intercept", &[2], &[0.5, 1.5]), 10.0, -1.0).unwrap_err();
    assert!(err.to_string().contains("max_weight_rate"), "{err}");
}

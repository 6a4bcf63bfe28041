//! DE and DE-Q on the standard test functions: known minima reached, DE-Q cheaper on smooth
//! problems, the same seed gives the same result, bad bounds are refused.
use vbi_update::optimize::test_functions::{rastrigin, rosenbrock, sphere};
use vbi_update::optimize::{minimize, DeError, DeOptions, Strategy};

fn opts(quadratic: bool, strategy: Strategy, seed: u64) -> DeOptions {
    DeOptions { quadratic, strategy, seed, vtr: 1e-10, max_generations: 2000, np: 20, ..Default::default() }
}

#[test]
fn every_strategy_reaches_the_sphere_and_rosenbrock_minima() {
    for strategy in [Strategy::Rand1, Strategy::Best1, Strategy::CurrentToBest1] {
        for quadratic in [false, true] {
            let r = minimize(sphere, &[-5.0; 3], &[5.0; 3], &opts(quadratic, strategy, 3)).unwrap();
            assert!(r.value <= 1e-10, "{strategy:?} q={quadratic}: sphere {}", r.value);
            let r = minimize(rosenbrock, &[-2.0; 2], &[2.0; 2], &opts(quadratic, strategy, 3)).unwrap();
            assert!(
                r.value <= 1e-8 && (r.x[0] - 1.0).abs() < 1e-3 && (r.x[1] - 1.0).abs() < 1e-3,
                "{strategy:?} q={quadratic}: rosenbrock {r:?}"
            );
        }
    }
}

#[test]
fn rastrigin_global_minimum_is_found_among_its_local_ones() {
    let o = DeOptions { np: 40, f: 0.5, cr: 0.3, vtr: 1e-8, max_generations: 3000, seed: 11, ..Default::default() };
    let r = minimize(rastrigin, &[-5.12; 2], &[5.12; 2], &o).unwrap();
    assert!(r.value <= 1e-8 && r.x.iter().all(|x| x.abs() < 1e-4), "{r:?}");
}

#[test]
fn de_q_needs_fewer_evaluations_than_de_on_smooth_problems() {
    // the same target value on each problem, several seeds (median)
    let median = |quadratic: bool, f: &(dyn Fn(&[f64]) -> f64 + Sync), lo: f64, hi: f64| {
        let mut e: Vec<usize> = (1..=5)
            .map(|seed| {
                // run to the value to reach (the agreement rule off): the cost of reaching the same objective
                let o = DeOptions {
                    quadratic,
                    seed,
                    vtr: 1e-8,
                    vtr1: 0.0,
                    vtr2: 0.0,
                    f_atol: 0.0,
                    np: 20,
                    max_generations: 5000,
                    ..Default::default()
                };
                let r = minimize(|x| f(x), &[lo; 2], &[hi; 2], &o).unwrap();
                assert!(
                    r.value <= 1e-8,
                    "q={quadratic} seed {seed}: {} after {} evaluations, converged {}",
                    r.value,
                    r.evaluations,
                    r.converged
                );
                r.evaluations
            })
            .collect();
        e.sort();
        e[2]
    };
    for (name, f, lo, hi) in [("sphere", &sphere as &(dyn Fn(&[f64]) -> f64 + Sync), -5.0, 5.0), ("rosenbrock", &rosenbrock, -2.0, 2.0)] {
        let (de, deq) = (median(false, f, lo, hi), median(true, f, lo, hi));
        eprintln!("{name}: DE {de} evaluations, DE-Q {deq}");
        assert!(deq < de, "{name}: DE-Q {deq} vs DE {de}");
    }
}

#[test]
fn same_seed_same_result_and_bad_bounds_are_refused() {
    let o = opts(true, Strategy::Rand1, 9);
    let a = minimize(rosenbrock, &[-2.0; 2], &[2.0; 2], &o).unwrap();
    let b = minimize(rosenbrock, &[-2.0; 2], &[2.0; 2], &o).unwrap();
    assert_eq!(a, b);
    assert_eq!(minimize(sphere, &[1.0, 0.0], &[0.0, 1.0], &o).unwrap_err(), DeError::Bounds { index: 0, lo: 1.0, hi: 0.0 });
    // a failing evaluation (NaN) is a penalty, not an abort
    let r = minimize(|x| if x[0] > 0.0 { f64::NAN } else { sphere(x) }, &[-1.0; 2], &[1.0; 2], &o).unwrap();
    assert!(r.value < 1e-6 && r.x[0] <= 0.0);
}

#[test]
fn polish_refines_a_nearby_point_to_the_minimum_and_never_returns_worse() {
    use vbi_update::optimize::{polish, PolishOptions};
    // a skewed quadratic with its minimum at (1, -2, 0.5), started 10 % of the box away
    let q = |x: &[f64]| (x[0] - 1.0).powi(2) + 10.0 * (x[1] + 2.0 + 0.5 * (x[0] - 1.0)).powi(2) + 3.0 * (x[2] - 0.5).powi(2);
    let o = PolishOptions { vtr1: 0.0, f_atol: 1e-14, vtr2: 1e-7, max_evaluations: 5000, ..Default::default() };
    let r = polish(q, &[2.0, -1.0, 1.5], &[-5.0; 3], &[5.0; 3], &o).unwrap();
    assert!(r.converged && r.value <= 1e-10, "{r:?}");
    assert!((r.x[0] - 1.0).abs() < 1e-4 && (r.x[1] + 2.0).abs() < 1e-4 && (r.x[2] - 0.5).abs() < 1e-4, "{r:?}");
    // Rosenbrock from (-1, 1): the valley followed to (1, 1)
    let r = polish(rosenbrock, &[-1.0, 1.0], &[-2.0; 2], &[2.0; 2], &o).unwrap();
    assert!(r.value <= 1e-8, "{r:?}");
    // a minimum outside the box: the answer is on the bound, inside it, and no worse than the start
    let r = polish(sphere, &[3.0, 4.0], &[2.0, 2.0], &[5.0, 5.0], &o).unwrap();
    assert!((r.x[0] - 2.0).abs() < 1e-6 && (r.x[1] - 2.0).abs() < 1e-6, "{r:?}");
    // a start at a local minimum of Rastrigin stays there: polish is local, never worse
    let start = [1.0, 0.0];
    let r = polish(rastrigin, &start, &[-5.12; 2], &[5.12; 2], &PolishOptions { step: 0.01, ..o.clone() }).unwrap();
    assert!(r.value <= rastrigin(&start) && r.value > 0.5, "{r:?}");
    // bad bounds are refused, as by DE
    assert!(matches!(polish(sphere, &[0.0], &[1.0], &[0.0], &o), Err(DeError::Bounds { index: 0, .. })));
}

//! Bounds: the first feasible of up to 100 samples, else the 101st clipped
//! (docs/optimizer.md §2.3).

use crate::support::{bits, generation};
use spikewalk_engine::optim::functions::sphere;
use spikewalk_engine::optim::{Bounds, Cma, CmaOptions, EsKind, OptimError, Optimizer, RngMode};

fn options(bounds: Option<Bounds>, n_max_resampling: usize) -> CmaOptions {
    CmaOptions {
        bounds,
        n_max_resampling,
        rng: RngMode::Numpy,
        ..CmaOptions::default()
    }
}

#[test]
fn bounded_samples_always_lie_within_the_bounds() {
    let bounds = Bounds::new(vec![-1.0, 0.0, -0.5], vec![2.0, 0.5, 3.0]).unwrap();
    for kind in [EsKind::Cma, EsKind::SepCma] {
        let mut opt = kind
            .build(&[0.0, 0.0, 0.0], 2.0, 5, options(Some(bounds.clone()), 100))
            .unwrap();
        for _ in 0..40 {
            let told = generation(&mut opt, |x| sphere(&[x[0] - 3.0, x[1] + 1.0, x[2]]));
            for (x, _) in &told {
                assert!(bounds.contains(x), "{kind}: {x:?} outside the bounds");
            }
        }
    }
}

#[test]
fn the_first_feasible_sample_is_returned() {
    let bounds = Bounds::uniform(3, -0.5, 0.5).unwrap();
    let mut bounded = Cma::new(&[0.0; 3], 1.0, 13, options(Some(bounds.clone()), 100)).unwrap();
    let mut free = Cma::new(&[0.0; 3], 1.0, 13, options(None, 100)).unwrap();
    for _ in 0..5 {
        let x = bounded.ask();
        let mut skipped = 0;
        let expected = loop {
            let y = free.ask();
            if bounds.contains(&y) {
                break y;
            }
            skipped += 1;
        };
        assert!(skipped < 100);
        assert_eq!(bits(&x), bits(&expected));
    }
}

#[test]
fn after_100_infeasible_samples_the_next_one_is_clipped() {
    // Almost no sample lands in [0, 1e-12]³, so every ask exhausts the resamples.
    let bounds = Bounds::uniform(3, 0.0, 1e-12).unwrap();
    let mut bounded = Cma::new(&[0.0; 3], 1.0, 17, options(Some(bounds.clone()), 100)).unwrap();
    let mut free = Cma::new(&[0.0; 3], 1.0, 17, options(None, 100)).unwrap();
    for _ in 0..3 {
        let x = bounded.ask();
        let samples: Vec<Vec<f64>> = (0..101).map(|_| free.ask()).collect();
        assert!(samples[..100].iter().all(|y| !bounds.contains(y)));
        let mut expected = samples[100].clone();
        bounds.clip(&mut expected);
        assert_eq!(bits(&x), bits(&expected));
        assert!(bounds.contains(&x));
    }
}

#[test]
fn zero_resamples_clips_the_first_sample() {
    let bounds = Bounds::uniform(2, -0.1, 0.1).unwrap();
    let mut bounded = Cma::new(&[0.0; 2], 1.0, 2, options(Some(bounds.clone()), 0)).unwrap();
    let mut free = Cma::new(&[0.0; 2], 1.0, 2, options(None, 0)).unwrap();
    let mut expected = free.ask();
    bounds.clip(&mut expected);
    assert_eq!(bits(&bounded.ask()), bits(&expected));
}

#[test]
fn clipping_is_inclusive_and_coordinate_wise() {
    let bounds = Bounds::from_rows(&[[0.0, 1.0], [-2.0, -1.0]]).unwrap();
    assert!(bounds.contains(&[0.0, -1.0]));
    assert!(bounds.contains(&[1.0, -2.0]));
    assert!(!bounds.contains(&[1.0 + 1e-15, -1.5]));
    let mut x = [5.0, -7.0];
    bounds.clip(&mut x);
    assert_eq!(x, [1.0, -2.0]);
}

#[test]
fn bad_bounds_and_a_mean_outside_them_are_errors() {
    assert!(matches!(
        Bounds::new(vec![0.0, 2.0], vec![1.0, 1.0]),
        Err(OptimError::InvalidBounds { index: 1, .. })
    ));
    assert!(matches!(
        Bounds::new(vec![f64::NAN], vec![1.0]),
        Err(OptimError::InvalidBounds { index: 0, .. })
    ));
    assert!(matches!(
        Bounds::new(vec![0.0, 0.0], vec![1.0]),
        Err(OptimError::BoundsDimension { .. })
    ));
    let bounds = Bounds::uniform(3, 0.0, 1.0).unwrap();
    assert!(matches!(
        Cma::new(&[0.5, 1.5, 0.5], 1.0, 1, options(Some(bounds.clone()), 100)),
        Err(OptimError::MeanOutsideBounds { index: 1, .. })
    ));
    assert!(matches!(
        Cma::new(&[0.5, 0.5], 1.0, 1, options(Some(bounds), 100)),
        Err(OptimError::BoundsDimension {
            expected: 2,
            found: 3
        })
    ));
}

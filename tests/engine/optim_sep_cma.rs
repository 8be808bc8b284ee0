//! Separable CMA-ES: its own constants, and a covariance that stays diagonal
//! (docs/optimizer.md §3).

use crate::support::{assert_close, assert_rel, bits, generation};
use spikewalk_engine::optim::functions::ellipsoid;
use spikewalk_engine::optim::rng::NumpyRandom;
use spikewalk_engine::optim::{sep_cma, Cma, CmaOptions, Optimizer, RngMode, SepCma};

#[test]
fn sep_cma_constants_match_the_reference_table() {
    // n, λ, μ_eff, c_σ, d_σ, c_c, c₁, c_μ.
    let rows = [
        (
            10,
            10,
            3.4147720863376096,
            0.32987190183678816,
            1.3298719018367882,
            0.2857142857142857,
            0.015254974843195806,
            0.12984017559721336,
        ),
        (
            10,
            12,
            3.9808691729539927,
            0.3522121931473287,
            1.3522121931473288,
            0.2857142857142857,
            0.015189388606320615,
            0.15633329778738003,
        ),
    ];
    for (n, lambda, mu_eff, c_sigma, d_sigma, c_c, c1, c_mu) in rows {
        let p = sep_cma::parameters(n, lambda).unwrap();
        assert_rel("mu_eff", p.mu_eff, mu_eff, 1e-9);
        assert_rel("c_sigma", p.c_sigma, c_sigma, 1e-9);
        assert_rel("d_sigma", p.d_sigma, d_sigma, 1e-9);
        assert_rel("c_c", p.c_c, c_c, 1e-9);
        assert_rel("c1", p.c1, c1, 1e-9);
        assert_rel("c_mu", p.c_mu, c_mu, 1e-9);
        assert_eq!(p.weights.len(), lambda / 2, "only mu weights");
        assert_rel("sum of weights", p.sum_weights, 1.0, 1e-12);
    }
    let p = sep_cma::parameters(10, 12).unwrap();
    assert_close(
        "weights (10, 12)",
        &p.weights,
        &[0.381835, 0.245822, 0.166260, 0.109810, 0.066024, 0.030248],
        1e-6,
    );
}

/// An ellipsoid rotated by 45° in each coordinate pair, so that the best covariance is
/// far from diagonal.
fn rotated_ellipsoid(x: &[f64]) -> f64 {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let rotated: Vec<f64> = x
        .chunks(2)
        .flat_map(|p| [h * (p[0] + p[1]), h * (p[0] - p[1])])
        .collect();
    ellipsoid(&rotated)
}

#[test]
fn sep_cma_samples_and_adapts_with_a_diagonal_covariance() {
    let n = 4;
    let options = CmaOptions {
        rng: RngMode::Numpy,
        ..CmaOptions::default()
    };
    let mut sep = SepCma::new(&[1.0; 4], 0.5, 21, options.clone()).unwrap();
    let mut full = Cma::new(&[1.0; 4], 0.5, 21, options).unwrap();
    // The same stream, drawn by hand: every sep sample uses exactly n normals, in order.
    let mut normals = NumpyRandom::new(21);
    for _ in 0..60 {
        let mean = sep.mean().to_vec();
        let sigma = sep.sigma();
        let diagonal = sep.covariance_diagonal().to_vec();
        let xs = sep.ask_population();
        for x in &xs {
            let expected: Vec<f64> = (0..n)
                .map(|i| mean[i] + sigma * (diagonal[i].sqrt() * normals.next_normal()))
                .collect();
            assert_eq!(
                bits(x),
                bits(&expected),
                "a coordinate mixed in other coordinates' normals"
            );
        }
        let told: Vec<(Vec<f64>, f64)> = xs
            .into_iter()
            .map(|x| (x.clone(), rotated_ellipsoid(&x)))
            .collect();
        sep.tell(&told).unwrap();
        generation(&mut full, rotated_ellipsoid);
    }
    let c = sep.covariance();
    for i in 0..n {
        for j in 0..n {
            if i != j {
                assert_eq!(c[(i, j)], 0.0);
            }
        }
    }
    let d = sep.covariance_diagonal();
    let spread =
        d.iter().copied().fold(0.0, f64::max) / d.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(spread > 1.5, "the diagonal did not adapt: {d:?}");
    // The full variant, on the same problem, does learn the correlations sep cannot.
    let cf = full.covariance();
    let off_diagonal = (0..n)
        .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
        .map(|(i, j)| cf[(i, j)].abs() / (cf[(i, i)] * cf[(j, j)]).sqrt())
        .fold(0.0, f64::max);
    assert!(
        off_diagonal > 0.5,
        "full CMA correlation only {off_diagonal}"
    );
}

//! Full CMA-ES: constants, the numpy-mode trace against the Python reference, termination,
//! input errors and ranking rules (docs/optimizer.md §1, §2, §4, §5).

use crate::support::{assert_close, assert_rel, bits, generation};
use spikewalk_engine::optim::functions::sphere;
use spikewalk_engine::optim::rng::NumpyRandom;
use spikewalk_engine::optim::{
    cma, Cma, CmaOptions, OptimError, Optimizer, OptimizerState, RngMode, SepCma, StopReason,
};

fn numpy() -> CmaOptions {
    CmaOptions {
        rng: RngMode::Numpy,
        ..CmaOptions::default()
    }
}

/// One row of the docs/optimizer.md §2.1 reference table.
struct Row {
    n: usize,
    lambda: usize,
    mu_eff: f64,
    c_sigma: f64,
    d_sigma: f64,
    c_c: f64,
    c1: f64,
    c_mu: f64,
    sum_w: f64,
    weights: &'static [f64],
}

const ROWS: [Row; 3] = [
    Row {
        n: 10,
        lambda: 10,
        mu_eff: 3.1672992814107026,
        c_sigma: 0.2844285879463675,
        d_sigma: 1.2844285879463675,
        c_c: 0.29499038303562225,
        c1: 0.015283824524751714,
        c_mu: 0.02015428276120838,
        sum_w: -0.7583412769304296,
        weights: &[
            0.456273, 0.270753, 0.162231, 0.085234, 0.025510, -0.085321, -0.236477, -0.367414,
            -0.482908, -0.586222,
        ],
    },
    Row {
        n: 10,
        lambda: 12,
        mu_eff: 3.729458934303068,
        c_sigma: 0.30590627067232273,
        d_sigma: 1.3059062706723228,
        c_c: 0.2965535049787113,
        c1: 0.015218446463090412,
        c_mu: 0.027043953976393947,
        sum_w: -0.5627300829003872,
        weights: &[
            0.402403, 0.253389, 0.166222, 0.104375, 0.056403, 0.017208, -0.053194, -0.149041,
            -0.233584, -0.309210, -0.377623, -0.440078,
        ],
    },
    Row {
        n: 3,
        lambda: 7,
        mu_eff: 2.2548150822016044,
        c_sigma: 0.4149090010980616,
        d_sigma: 1.4149090010980616,
        c_c: 0.5588013228860189,
        c1: 0.09640963257927214,
        c_mu: 0.05124308701358615,
        sum_w: -1.2584475245333522,
        weights: &[
            0.585645, 0.292823, 0.121532, 0.0, -0.424127, -0.770664, -1.063657,
        ],
    },
];

#[test]
fn cma_constants_match_the_reference_table() {
    for row in &ROWS {
        let p = cma::parameters(row.n, row.lambda).unwrap();
        let at = |name: &str| format!("{name} (n = {}, lambda = {})", row.n, row.lambda);
        assert_eq!(p.mu, row.lambda / 2);
        assert_rel(&at("mu_eff"), p.mu_eff, row.mu_eff, 1e-9);
        assert_rel(&at("c_sigma"), p.c_sigma, row.c_sigma, 1e-9);
        assert_rel(&at("d_sigma"), p.d_sigma, row.d_sigma, 1e-9);
        assert_rel(&at("c_c"), p.c_c, row.c_c, 1e-9);
        assert_rel(&at("c1"), p.c1, row.c1, 1e-9);
        assert_rel(&at("c_mu"), p.c_mu, row.c_mu, 1e-9);
        assert_rel(&at("sum of weights"), p.sum_weights, row.sum_w, 1e-9);
        assert_eq!(p.c_m, 1.0);
        assert_close(&at("weights"), &p.weights, row.weights, 1e-6);
        let positive: f64 = p.weights.iter().filter(|w| **w > 0.0).sum();
        assert_rel(&at("sum of positive weights"), positive, 1.0, 1e-12);
    }
    assert_rel(
        "chi_10",
        cma::parameters(10, 10).unwrap().chi_n,
        3.0847265651690123,
        1e-9,
    );
}

#[test]
fn odd_population_has_an_exactly_zero_middle_weight() {
    let p = cma::parameters(3, 7).unwrap();
    assert_eq!(p.weights[3], 0.0);
}

#[test]
fn default_population_is_four_plus_three_log_n() {
    let opt = Cma::new(&[0.0; 10], 1.0, 1, CmaOptions::default()).unwrap();
    assert_eq!(opt.population_size(), 10);
    let opt = Cma::new(&[0.0; 3], 1.0, 1, CmaOptions::default()).unwrap();
    assert_eq!(opt.population_size(), 7);
}

#[test]
fn numpy_mode_normals_match_numpy_for_seed_7() {
    let mut rng = NumpyRandom::new(7);
    let expected = [
        1.690525703800356,
        -0.4659373705408328,
        0.0328201636785844,
        0.40751628299650783,
    ];
    let drawn: Vec<f64> = (0..4).map(|_| rng.next_normal()).collect();
    assert_eq!(bits(&drawn), bits(&expected), "{drawn:?}");
}

/// The trace of docs/optimizer.md §5: seed 7, mean (1, −2, 0.5), σ = 0.5, sphere, one
/// generation.
fn first_generation_trace(opt: &mut dyn Optimizer) {
    let xs = opt.ask_population();
    assert_eq!(xs.len(), 7);
    assert_close(
        "first sample",
        &xs[0],
        &[1.845262851900178, -2.2329686852704165, 0.5164100818392922],
        1e-12,
    );
    let told: Vec<(Vec<f64>, f64)> = xs.into_iter().map(|x| (x.clone(), sphere(&x))).collect();
    assert!((told[0].1 - 8.657823514626335).abs() <= 1e-12);
    opt.tell(&told).unwrap();
}

const TRACE_MEAN: [f64; 3] = [0.6849296605276878, -1.913876826918497, 0.4903095896538834];

#[test]
fn cma_first_generation_matches_the_python_reference_trace() {
    let mut opt = Cma::new(&[1.0, -2.0, 0.5], 0.5, 7, numpy()).unwrap();
    first_generation_trace(&mut opt);
    assert_close("m", opt.mean(), &TRACE_MEAN, 1e-12);
    assert!(
        (opt.sigma() - 0.43160617374175486).abs() <= 1e-12,
        "sigma {}",
        opt.sigma()
    );
    assert_close(
        "p_sigma",
        opt.p_sigma(),
        &[
            -0.7673553233599031,
            0.2097534012227939,
            -0.023601040888483617,
        ],
        1e-12,
    );
    assert_close(
        "p_c",
        opt.p_c(),
        &[
            -0.8491484521389476,
            0.23211121439718943,
            -0.026116698130892353,
        ],
        1e-12,
    );
    let expected_c = [
        [
            1.0440723779106376,
            -0.017504901307334546,
            -0.02133618890979663,
        ],
        [
            -0.017504901307334546,
            0.8184356834808609,
            0.13514874487381265,
        ],
        [
            -0.02133618890979663,
            0.13514874487381265,
            0.8529850051540737,
        ],
    ];
    let c = opt.covariance();
    for (i, row) in expected_c.iter().enumerate() {
        let actual: Vec<f64> = (0..3).map(|j| c[(i, j)]).collect();
        assert_close(&format!("C row {i}"), &actual, row, 1e-12);
    }
}

#[test]
fn sep_cma_first_two_generations_match_the_python_reference_trace() {
    let mut opt = SepCma::new(&[1.0, -2.0, 0.5], 0.5, 7, numpy()).unwrap();
    first_generation_trace(&mut opt);
    assert_close("m", opt.mean(), &TRACE_MEAN, 1e-12);
    assert!(
        (opt.sigma() - 0.42723302131638513).abs() <= 1e-12,
        "sigma {}",
        opt.sigma()
    );
    assert_close(
        "p_sigma",
        opt.p_sigma(),
        &[
            -0.8277122053902362,
            0.22625170508238343,
            -0.02545739764699554,
        ],
        1e-12,
    );
    assert_close(
        "p_c",
        opt.p_c(),
        &[
            -0.8549189383019832,
            0.2336885529033016,
            -0.026294177162749333,
        ],
        1e-12,
    );
    assert_close(
        "diag C",
        opt.covariance_diagonal(),
        &[1.0434700230683094, 0.7619201502244781, 0.7141763245878529],
        1e-12,
    );
    generation(&mut opt, sphere);
    assert!(
        (opt.sigma() - 0.5545865212694266).abs() <= 1e-12,
        "sigma {}",
        opt.sigma()
    );
}

#[test]
fn first_generation_samples_are_exactly_mean_plus_sigma_z() {
    let mut opt = Cma::new(&[1.0, -2.0, 0.5], 0.5, 7, numpy()).unwrap();
    let mut rng = NumpyRandom::new(7);
    for _ in 0..7 {
        let x = opt.ask();
        let expected: Vec<f64> = [1.0, -2.0, 0.5]
            .iter()
            .map(|m| m + 0.5 * rng.next_normal())
            .collect();
        assert_eq!(bits(&x), bits(&expected));
    }
}

#[test]
fn tolfun_stops_a_constant_function_right_after_t_generations() {
    // n = 10, λ = 10: T = 10 + ⌈30·10/10⌉ = 40.
    let mut opt = Cma::new(&[0.5; 10], 1.0, 3, CmaOptions::default()).unwrap();
    for g in 1..=40 {
        generation(&mut opt, |_| 1.0);
        assert_eq!(opt.stop_reason(), None, "stopped early at generation {g}");
    }
    generation(&mut opt, |_| 1.0);
    assert_eq!(opt.stop_reason(), Some(StopReason::TolFun));
}

#[test]
fn tolxup_stops_a_diverging_run() {
    let mut opt = Cma::new(&[0.0; 4], 1.0, 5, CmaOptions::default()).unwrap();
    let mut reason = None;
    for _ in 0..2000 {
        generation(&mut opt, |x| -sphere(x));
        reason = opt.stop_reason();
        if reason.is_some() {
            break;
        }
    }
    assert_eq!(reason, Some(StopReason::TolXUp));
}

#[test]
fn no_effect_coord_stops_when_steps_vanish_against_the_mean() {
    let mut opt = Cma::new(&[1e20, 0.0, 0.0], 1e-6, 1, CmaOptions::default()).unwrap();
    assert_eq!(opt.stop_reason(), Some(StopReason::NoEffectCoord));
}

/// Edits a fresh `cma` state's σ, p_c, mean and C through its JSON form.
fn edited_cma(n: usize, sigma: f64, p_c: f64, mean: f64, diag_c: &[f64]) -> Box<dyn Optimizer> {
    let opt = Cma::new(&vec![mean; n], 1.0, 1, CmaOptions::default()).unwrap();
    let mut state = serde_json::to_value(opt.state()).unwrap();
    let cma = &mut state["cma"];
    cma["core"]["sigma"] = sigma.into();
    cma["core"]["p_c"] = vec![p_c; n].into();
    let mut c = vec![0.0; n * n];
    for (i, &v) in diag_c.iter().enumerate() {
        c[i * n + i] = v;
    }
    cma["c"]["data"] = c.into();
    serde_json::from_value::<OptimizerState>(state)
        .unwrap()
        .into_optimizer()
        .unwrap()
}

#[test]
fn tolx_compares_the_variance_and_the_signed_evolution_path() {
    // σ₀ = 1 so tolx = 1e-12. σ·C_ii = 1e-13 < tolx although σ·√C_ii = 1e-11 is not, and
    // σ·p_c = −1e-6 < tolx although |σ·p_c| is not: the reference's TolX fires.
    let mut opt = edited_cma(3, 1e-9, -1e3, 0.0, &[1e-4; 3]);
    assert_eq!(opt.stop_reason(), Some(StopReason::TolX));
    // The same with a positive path does not fire.
    let mut opt = edited_cma(3, 1e-9, 1e3, 0.0, &[1e-4; 3]);
    assert_eq!(opt.stop_reason(), None);
}

#[test]
fn condition_cov_stops_when_cond_c_exceeds_1e28() {
    let mut opt = edited_cma(2, 1.0, 0.0, 0.0, &[1.0, 1e-30]);
    assert_eq!(opt.stop_reason(), Some(StopReason::ConditionCov));
    let mut opt = edited_cma(2, 1.0, 0.0, 0.0, &[1.0, 1e-26]);
    assert_eq!(opt.stop_reason(), None);
}

#[test]
fn a_huge_step_size_or_an_oversized_covariance_is_refused_before_allocation() {
    assert!(matches!(
        Cma::new(&[0.0; 3], 1e300, 1, CmaOptions::default()),
        Err(OptimError::InvalidSigma { .. })
    ));
    let error = Cma::new(&vec![0.0; 100_000], 1.0, 1, CmaOptions::default()).unwrap_err();
    assert!(
        matches!(error, OptimError::TooLarge { dim: 100_000, .. }),
        "{error:?}"
    );
    assert!(error.to_string().contains("sep-cma"), "{error}");
    // Separable CMA-ES keeps vectors only: the same dimension fits.
    assert!(SepCma::new(&vec![0.0; 100_000], 1.0, 1, CmaOptions::default()).is_ok());
    // The population is part of the estimate: a huge one is refused, not allocated.
    let huge = CmaOptions {
        population_size: Some(usize::MAX),
        ..CmaOptions::default()
    };
    assert!(matches!(
        SepCma::new(&[0.0; 3], 1.0, 1, huge),
        Err(OptimError::TooLarge { .. })
    ));
}

#[test]
fn construction_rejects_bad_input_with_errors() {
    let new =
        |mean: &[f64], sigma: f64, options: CmaOptions| Cma::new(mean, sigma, 1, options).map(drop);
    assert!(matches!(
        new(&[0.0; 3], 0.0, CmaOptions::default()),
        Err(OptimError::InvalidSigma { .. })
    ));
    assert!(matches!(
        new(&[0.0; 3], -1.0, CmaOptions::default()),
        Err(OptimError::InvalidSigma { .. })
    ));
    assert!(matches!(
        new(&[0.0; 3], f64::NAN, CmaOptions::default()),
        Err(OptimError::InvalidSigma { .. })
    ));
    assert!(matches!(
        new(&[], 1.0, CmaOptions::default()),
        Err(OptimError::DimensionTooSmall { .. })
    ));
    assert!(matches!(
        new(&[0.0, 1e32], 1.0, CmaOptions::default()),
        Err(OptimError::MeanOutOfRange { index: 1, .. })
    ));
    let lambda_one = CmaOptions {
        population_size: Some(1),
        ..CmaOptions::default()
    };
    assert!(matches!(
        new(&[0.0; 3], 1.0, lambda_one),
        Err(OptimError::PopulationTooSmall { found: 1 })
    ));
    let big_seed = Cma::new(&[0.0; 3], 1.0, 1 << 33, numpy());
    assert!(matches!(
        big_seed,
        Err(OptimError::NumpySeedTooLarge { .. })
    ));
    assert!(matches!(
        SepCma::new(&[0.0], 1.0, 1, CmaOptions::default()),
        Err(OptimError::DimensionTooSmall { min: 2, .. })
    ));
    assert!(
        Cma::new(&[0.0], 1.0, 1, CmaOptions::default()).is_ok(),
        "cma accepts n = 1"
    );
}

#[test]
fn tell_rejects_bad_solutions_and_leaves_the_state_unchanged() {
    let mut opt = Cma::new(&[0.0; 3], 1.0, 1, CmaOptions::default()).unwrap();
    let xs = opt.ask_population();
    let before = serde_json::to_string(&opt.state()).unwrap();
    let mut told: Vec<(Vec<f64>, f64)> = xs.iter().map(|x| (x.clone(), sphere(x))).collect();

    let err = opt.tell(&told[..6]).unwrap_err();
    assert_eq!(
        err,
        OptimError::WrongSolutionCount {
            expected: 7,
            found: 6
        }
    );
    told[2].0.push(0.0);
    assert!(matches!(
        opt.tell(&told),
        Err(OptimError::SolutionDimension { index: 2, .. })
    ));
    told[2].0.pop();
    told[4].0[1] = f64::NAN;
    assert!(matches!(
        opt.tell(&told),
        Err(OptimError::SolutionOutOfRange {
            index: 4,
            coordinate: 1,
            ..
        })
    ));
    told[4].0[1] = -1e32;
    assert!(matches!(
        opt.tell(&told),
        Err(OptimError::SolutionOutOfRange { index: 4, .. })
    ));

    assert_eq!(serde_json::to_string(&opt.state()).unwrap(), before);
    assert_eq!(opt.generation(), 0);
}

#[test]
fn nan_fitness_ranks_exactly_like_positive_infinity() {
    let start = Cma::new(&[0.3; 4], 0.7, 11, CmaOptions::default()).unwrap();
    let (mut with_nan, mut with_inf) = (start.clone(), start);
    let xs = with_nan.ask_population();
    assert_eq!(
        bits(&xs.concat()),
        bits(&with_inf.ask_population().concat())
    );
    let told = |bad: f64| -> Vec<(Vec<f64>, f64)> {
        xs.iter()
            .enumerate()
            .map(|(i, x)| (x.clone(), if i == 1 { bad } else { sphere(x) }))
            .collect()
    };
    with_nan.tell(&told(f64::NAN)).unwrap();
    with_inf.tell(&told(f64::INFINITY)).unwrap();
    assert_eq!(
        serde_json::to_string(&with_nan.state()).unwrap(),
        serde_json::to_string(&with_inf.state()).unwrap()
    );
    // And +inf ranks last: telling it changes the result compared with a finite value.
    let mut finite = Cma::new(&[0.3; 4], 0.7, 11, CmaOptions::default()).unwrap();
    finite.ask_population();
    let mut low = told(0.0);
    low[1].1 = -1.0;
    finite.tell(&low).unwrap();
    assert_ne!(bits(finite.mean()), bits(with_inf.mean()));
}

#[test]
fn ties_keep_ask_order_like_a_stable_sort() {
    // All-equal fitness ranks in ask order, exactly like strictly increasing fitness.
    let start = Cma::new(&[0.1, 0.2, 0.3], 1.0, 4, CmaOptions::default()).unwrap();
    let (mut tied, mut increasing) = (start.clone(), start);
    let xs = tied.ask_population();
    increasing.ask_population();
    tied.tell(&xs.iter().map(|x| (x.clone(), 5.0)).collect::<Vec<_>>())
        .unwrap();
    increasing
        .tell(
            &xs.iter()
                .enumerate()
                .map(|(i, x)| (x.clone(), i as f64))
                .collect::<Vec<_>>(),
        )
        .unwrap();
    assert_eq!(bits(tied.mean()), bits(increasing.mean()));
    assert_eq!(tied.sigma().to_bits(), increasing.sigma().to_bits());
    assert_eq!(
        bits(tied.covariance().as_slice()),
        bits(increasing.covariance().as_slice())
    );
}

#[test]
fn cma_converges_on_sphere_and_the_covariance_stays_symmetric_up_to_rounding() {
    let mut opt = Cma::new(&[2.0; 5], 1.0, 9, CmaOptions::default()).unwrap();
    let mut best = f64::INFINITY;
    for _ in 0..200 {
        let told = generation(&mut opt, sphere);
        best = told.iter().map(|p| p.1).fold(best, f64::min);
    }
    assert!(best < 1e-10, "best {best}");
    // Rebuilding C from (B, D) is symmetric only up to rounding, as in the reference.
    let c = opt.covariance();
    let scale = c.amax();
    assert!((c - c.transpose()).amax() <= 1e-12 * scale);
}

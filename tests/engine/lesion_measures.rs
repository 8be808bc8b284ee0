//! The lesion study's estimators on hand-made trains with known answers: mean absolute
//! difference, spike-difference fraction, van Rossum distance, transfer entropy, and the
//! labelled matrix's helpers.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use spikewalk_engine::lesion::measures::{
    mean_absolute_difference, spike_difference_fraction, van_rossum_distance,
};
use spikewalk_engine::lesion::transfer_entropy::transfer_entropy;
use spikewalk_engine::lesion::LabelledMatrix;

fn train(pattern: &str) -> Vec<bool> {
    pattern.chars().map(|c| c == '1').collect()
}

fn random_train(len: usize, seed: u64) -> Vec<bool> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..len).map(|_| rng.random_bool(0.5)).collect()
}

#[test]
fn identical_trains_have_zero_difference_and_zero_distance() {
    let a = random_train(200, 1);
    assert_eq!(spike_difference_fraction(&a, &a), 0.0);
    assert_eq!(van_rossum_distance(&a, &a, 10.0), 0.0);
    let inputs = [0.3, -1.5, 2.25];
    assert_eq!(mean_absolute_difference(&inputs, &inputs), 0.0);
}

#[test]
fn spike_difference_is_the_hamming_distance_over_the_length() {
    assert_eq!(
        spike_difference_fraction(&train("1100"), &train("1010")),
        0.5
    );
    assert_eq!(
        spike_difference_fraction(&train("1111"), &train("0000")),
        1.0
    );
    // Unequal lengths compare over the shorter train.
    assert_eq!(spike_difference_fraction(&train("10"), &train("1011")), 0.0);
    assert!(spike_difference_fraction(&[], &[]).is_nan());
}

#[test]
fn mean_absolute_difference_averages_the_absolute_gaps() {
    assert_eq!(
        mean_absolute_difference(&[1.0, 2.0, 3.0, 4.0], &[2.0, 2.0, 1.0, 4.0]),
        0.75
    );
    assert!(mean_absolute_difference(&[], &[1.0]).is_nan());
}

#[test]
fn one_unmatched_spike_has_the_closed_form_van_rossum_distance() {
    // D^2 = (1/tau) sum_k e^(-2k/tau) = 1 / (tau (1 - e^(-2/tau))), whatever the spike's
    // position, since the tail after the last update is included.
    for tau in [1.0_f64, 4.0, 10.0] {
        let expected = (1.0 / (tau * (1.0 - (-2.0 / tau).exp()))).sqrt();
        for position in [0, 7, 19] {
            let mut a = vec![false; 20];
            a[position] = true;
            let b = vec![false; 20];
            let distance = van_rossum_distance(&a, &b, tau);
            assert!(
                (distance - expected).abs() < 1e-12,
                "tau {tau}, spike at {position}: {distance} vs {expected}"
            );
        }
    }
    // For a long time constant the discrete distance tends to the continuous 1/sqrt(2).
    let far = van_rossum_distance(&[true], &[false], 1e4);
    assert!((far - 0.5_f64.sqrt()).abs() < 1e-3, "{far}");
}

#[test]
fn a_huge_time_constant_gives_the_long_time_limit_not_nan() {
    let spikes = random_train(50, 3);
    let silent = vec![false; 50];
    let count = spikes.iter().filter(|&&s| s).count() as f64;
    for tau in [1e300, f64::MAX] {
        assert_eq!(van_rossum_distance(&spikes, &spikes, tau), 0.0, "tau {tau}");
        // The filtered trains never decay: the difference ends at the spike count and its
        // tail gives D^2 = count^2 / 2.
        let far = van_rossum_distance(&spikes, &silent, tau);
        let limit = count / 2.0_f64.sqrt();
        assert!(
            (far - limit).abs() < 1e-12 * limit,
            "tau {tau}: {far} vs {limit}"
        );
    }
}

#[test]
fn a_shifted_spike_is_closer_than_a_missing_one() {
    let original = train("0001000000");
    let shifted = train("0000100000");
    let missing = train("0000000000");
    let tau = 5.0;
    let near = van_rossum_distance(&original, &shifted, tau);
    let absent = van_rossum_distance(&original, &missing, tau);
    assert!(near > 0.0 && near < absent, "{near} vs {absent}");
    // Symmetric.
    assert_eq!(
        van_rossum_distance(&shifted, &original, tau),
        van_rossum_distance(&original, &shifted, tau)
    );
}

#[test]
fn a_target_that_copies_its_source_with_lag_one_receives_one_bit() {
    let source = random_train(4000, 7);
    let mut target = vec![false];
    target.extend_from_slice(&source[..source.len() - 1]);
    let forward = transfer_entropy(&source, &target);
    let backward = transfer_entropy(&target, &source);
    // TE(X -> Y) = H(Y_t+1 | Y_t) - H(Y_t+1 | Y_t, X_t) = H(X_t | X_t-1) - 0, about 1 bit for
    // a fair coin; nothing flows back beyond the plug-in bias.
    assert!(forward > 0.99 && forward <= 1.0, "forward {forward}");
    assert!(backward < 0.005, "backward {backward}");
}

/// Shannon entropy (bits) of the empirical distribution of `keys`.
fn entropy_of<K: Ord>(keys: impl Iterator<Item = K>) -> f64 {
    let mut counts = std::collections::BTreeMap::new();
    let mut total = 0.0;
    for key in keys {
        *counts.entry(key).or_insert(0.0) += 1.0;
        total += 1.0;
    }
    counts
        .values()
        .map(|&count: &f64| -(count / total) * (count / total).log2())
        .sum()
}

#[test]
fn transfer_entropy_matches_its_conditional_entropy_form() {
    // A hand-made 40-update source and its lag-1 copy; the source is partly predictable from
    // its own past, so less than a bit flows.
    let source = train("0110100110010110100101101001011001101001");
    let target = train("0011010011001011010010110100101100110100");
    let t = 0..source.len() - 1;
    let next_present = entropy_of(t.clone().map(|t| (target[t + 1], target[t])));
    let present = entropy_of(t.clone().map(|t| target[t]));
    let all = entropy_of(t.clone().map(|t| (target[t + 1], target[t], source[t])));
    let present_source = entropy_of(t.map(|t| (target[t], source[t])));
    // H(Y+ | Y) - H(Y+ | Y, X) = [H(Y+, Y) - H(Y)] - [H(Y+, Y, X) - H(Y, X)]
    let expected = (next_present - present) - (all - present_source);
    let estimate = transfer_entropy(&source, &target);
    assert!(
        expected > 0.1,
        "the example should carry information: {expected}"
    );
    assert!(
        (estimate - expected).abs() < 1e-12,
        "{estimate} vs {expected}"
    );
}

#[test]
fn constant_or_self_driven_trains_carry_no_transfer_entropy() {
    let silent = vec![false; 100];
    let always = vec![true; 100];
    let noise = random_train(100, 3);
    assert_eq!(transfer_entropy(&silent, &always), 0.0);
    assert_eq!(transfer_entropy(&always, &silent), 0.0);
    // A constant source tells nothing; a constant target has nothing to learn.
    assert_eq!(transfer_entropy(&always, &noise), 0.0);
    assert_eq!(transfer_entropy(&noise, &silent), 0.0);
    // A train tells nothing about itself beyond its own past.
    assert_eq!(transfer_entropy(&noise, &noise), 0.0);
    assert!(transfer_entropy(&[true], &[false]).is_nan());
}

#[test]
fn labelled_matrix_reads_rows_and_ranks_off_diagonal_cells() {
    let labels: Vec<String> = ["a0", "a1", "a2"].map(String::from).to_vec();
    let matrix = LabelledMatrix::square(
        "demo",
        "row * 10 + column",
        ("lesioned", "affected"),
        &labels,
        |row, column| (row * 10 + column) as f64,
    );
    assert_eq!((matrix.rows(), matrix.columns()), (3, 3));
    assert_eq!(matrix.get(2, 1), 21.0);
    assert_eq!(matrix.row(1), &[10.0, 11.0, 12.0]);
    assert_eq!(matrix.corner_label(), "lesioned\\affected");
    assert_eq!(matrix.off_diagonal_row_means(), vec![1.5, 11.0, 20.5]);
    let ranked = matrix.largest_off_diagonal();
    assert_eq!(ranked.len(), 6);
    assert_eq!(ranked[0], (2, 1, 21.0));
    assert!(ranked.iter().all(|&(row, column, _)| row != column));
}

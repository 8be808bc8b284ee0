//! Sums and means with numpy's exact rounding, so that numbers derived from positions (a
//! robot's mean x, an environment's centre of mass) match EvoGym's Python code to the bit
//! (docs/physics.md §10).

/// `numpy.mean` of a contiguous float64 array: numpy's pairwise summation, then `/ n`.
pub fn numpy_mean(values: &[f64]) -> f64 {
    pairwise_sum(values) / values.len() as f64
}

/// numpy's `pairwise_sum_DOUBLE`: eight interleaved partial sums per block of 128,
/// halving recursively above that.
pub fn pairwise_sum(values: &[f64]) -> f64 {
    const BLOCK: usize = 128;
    let n = values.len();
    if n < 8 {
        let mut sum = 0.0;
        for &v in values {
            sum += v;
        }
        sum
    } else if n <= BLOCK {
        let mut r = [0.0; 8];
        r.copy_from_slice(&values[..8]);
        let mut i = 8;
        while i < n - n % 8 {
            for j in 0..8 {
                r[j] += values[i + j];
            }
            i += 8;
        }
        let mut sum = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for &v in &values[i..] {
            sum += v;
        }
        sum
    } else {
        let mut half = n / 2;
        half -= half % 8;
        pairwise_sum(&values[..half]) + pairwise_sum(&values[half..])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairwise_sum_matches_plain_sum_on_exact_values() {
        let values: Vec<f64> = (0..300).map(|i| i as f64).collect();
        assert_eq!(pairwise_sum(&values), (0..300).sum::<i64>() as f64);
        assert_eq!(pairwise_sum(&values[..5]), 10.0);
        assert_eq!(pairwise_sum(&values[..19]), 171.0);
    }

    #[test]
    fn pairwise_sum_uses_interleaved_accumulators() {
        // 1e16 + 1 + ... loses the ones when summed left to right, but numpy's eight lanes
        // pair the ones with each other first.
        let mut values = vec![1.0; 16];
        values[0] = 1e16;
        let sequential: f64 = values.iter().sum();
        assert_eq!(sequential, 1e16);
        assert_eq!(pairwise_sum(&values), 1e16 + 14.0);
    }
}

//! How much one network's behaviour differs between two runs: its inputs and outputs as
//! mean absolute differences, its spike trains as the fraction of differing control updates
//! and as a van Rossum distance.
//!
//! Every series here is sampled once per control update (the neurons' clock,
//! docs/control.md §6). Two series of unequal length are compared over the shorter one's
//! length (a diverged episode stops early).

/// Mean of `|a_i − b_i|` over the common length; NaN when that length is 0.
pub fn mean_absolute_difference(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    if n == 0 {
        return f64::NAN;
    }
    let total: f64 = a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum();
    total / n as f64
}

/// Fraction of control updates at which two spike trains differ (one spiked, the other did
/// not), over the common length; NaN when that length is 0. It is the Hamming distance of the
/// trains divided by their length.
pub fn spike_difference_fraction(a: &[bool], b: &[bool]) -> f64 {
    let n = a.len().min(b.len());
    if n == 0 {
        return f64::NAN;
    }
    let differing = a.iter().zip(b).filter(|(x, y)| x != y).count();
    differing as f64 / n as f64
}

/// The van Rossum distance between two spike trains on the control-update clock, with time
/// constant `tau` (in control updates, > 0).
///
/// van Rossum (2001), *A novel spike distance*, Neural Computation 13(4):751–763: each train
/// is convolved with the causal exponential kernel `H(t) e^(−t/τ)` and
/// `D² = (1/τ) ∫ (f(t) − g(t))² dt`. On the discrete clock the filtered trains are
/// `f_u = f_(u−1) e^(−1/τ) + s_u` (f_(−1) = 0), and the integral is the sum over updates with
/// unit spacing. After the last update both trains are silent and the difference keeps
/// decaying; that tail is summed in closed form (`d² r / (1 − r)`, `r = e^(−2/τ)`), so a spike
/// near the end counts as much as one at the start. One unmatched spike gives
/// `D² = 1 / (τ (1 − e^(−2/τ)))`, which tends to the continuous value 1/2 for large τ.
/// Identical trains give exactly 0. Trains of unequal length are compared over the shorter.
///
/// The tail's denominator `τ (1 − r)` is computed as `−τ · expm1(−2/τ)`, which tends to 2
/// for a huge τ where `1 − r` rounds to 0 (and the tail to 0/0): a huge τ gives the
/// continuous limit, and identical trains give 0 for every positive τ.
pub fn van_rossum_distance(a: &[bool], b: &[bool], tau: f64) -> f64 {
    let decay = (-1.0 / tau).exp();
    let mut filtered_a = 0.0;
    let mut filtered_b = 0.0;
    let mut sum = 0.0;
    for (&spike_a, &spike_b) in a.iter().zip(b) {
        filtered_a = filtered_a * decay + f64::from(u8::from(spike_a));
        filtered_b = filtered_b * decay + f64::from(u8::from(spike_b));
        let difference = filtered_a - filtered_b;
        sum += difference * difference;
    }
    let last = filtered_a - filtered_b;
    let ratio = decay * decay;
    let tail = last * last * ratio / (-tau * (-2.0 / tau).exp_m1());
    (sum / tau + tail).sqrt()
}

//! Transfer entropy between binary spike trains: how much a source's present spike tells
//! about a target's next spike beyond what the target's own present spike tells.
//!
//! Schreiber (2000), *Measuring information transfer*, Phys. Rev. Lett. 85(2):461–464, with
//! history length k = l = 1:
//!
//! ```text
//! TE(X → Y) = Σ p(y_(t+1), y_t, x_t) · log2[ p(y_(t+1) | y_t, x_t) / p(y_(t+1) | y_t) ]
//!           = H(Y_(t+1) | Y_t) − H(Y_(t+1) | Y_t, X_t)          (bits)
//! ```
//!
//! The probabilities are plug-in (maximum-likelihood) estimates: counts of the patterns over
//! the `n − 1` transitions t = 0..n−2, divided by `n − 1`. Terms with a zero count contribute
//! 0. The estimate lies in [0, 1] bit for binary trains. It is biased upwards on short
//! trains (by about 1 / ((n − 1) ln 2) bits for independent trains, the Miller–Madow
//! correction), so small values on short episodes are not evidence of flow. A constant
//! source or a constant target gives exactly 0.

/// Transfer entropy from `source` to `target` in bits (see the module docs), over the
/// trains' common length; NaN when that length is below 2 (no transition to count).
pub fn transfer_entropy(source: &[bool], target: &[bool]) -> f64 {
    let n = source.len().min(target.len());
    if n < 2 {
        return f64::NAN;
    }
    // counts[present][source_present][next]: y_t, x_t, y_(t+1).
    let mut counts = [[[0_u64; 2]; 2]; 2];
    for t in 0..n - 1 {
        let present = usize::from(target[t]);
        let source_present = usize::from(source[t]);
        let next = usize::from(target[t + 1]);
        counts[present][source_present][next] += 1;
    }
    let transitions = (n - 1) as f64;
    let mut entropy = 0.0;
    for by_present in &counts {
        let present_count: u64 = by_present.iter().flatten().sum();
        // c(y+, y) per y+.
        let pair = [
            by_present[0][0] + by_present[1][0],
            by_present[0][1] + by_present[1][1],
        ];
        for by_source in by_present {
            let joint_present: u64 = by_source.iter().sum();
            for (&triple, &pair) in by_source.iter().zip(&pair) {
                if triple == 0 {
                    continue;
                }
                // p(y+ | y, x) / p(y+ | y) = c(y+, y, x) c(y) / (c(y, x) c(y+, y)); integer
                // products, so a ratio of exactly 1 gives exactly 0.
                let ratio = (triple * present_count) as f64 / (joint_present * pair) as f64;
                entropy += triple as f64 / transitions * ratio.log2();
            }
        }
    }
    // Rounding can leave −0.0 or a tiny negative where the exact sum is 0.
    entropy.max(0.0)
}

//! Position-based edge-length limits (docs/physics.md §5.3), for `L` worlds in lockstep.
//!
//! Both passes only act on edges whose stress `|q| / L0` is outside a band. Most edges are
//! well inside it, and deciding that needs neither the square root nor the division: the
//! squared length against the band's squared ends, with a margin of 1e-9 that dwarfs every
//! rounding of the exact test, settles it. Edges near or outside the band take the exact
//! test: EvoGym's verdicts (from length thresholds that give its division's, see [`Band`])
//! and its arithmetic for the correction, so the result is the same bit for bit.

use std::ops::Range;

use super::constants::{RIGID_GAIN, RIGID_LIMIT, SOFT_GAIN, SOFT_LIMIT};
use super::springs::{gather_differences, Incidence};
use super::{lanes, Lanes};
use crate::world::{Model, VoxelType};

/// Relative margin of the squared-length shortcut.
const MARGIN: f64 = 1e-9;

/// One edge's band in one pass: the squared lengths strictly between `low` and `high`
/// are surely inside it; and EvoGym's exact test, `|q| / L0` against the band's ends, as
/// two thresholds on `|q|` that give the same verdicts without the division.
#[derive(Debug, Clone, Copy)]
pub struct Band {
    low: f64,
    high: f64,
    /// `|q| / L0` is beyond the upper end exactly when `|q| >= over_from`.
    over_from: f64,
    /// `|q| / L0` is beyond the lower end exactly when `|q| < under_below`.
    under_below: f64,
}

impl Band {
    /// The band `(lower, upper)` of relative length around `init` (with `inclusive`,
    /// a length at either end is outside).
    fn new(init: f64, (lower, upper): (f64, f64), inclusive: bool) -> Self {
        // A correctly rounded division only grows with its dividend, so each verdict flips
        // once as the length grows, at the first double where it does.
        let verdicts = |d: f64| beyond_band(d, init, (lower, upper), inclusive);
        Band {
            low: (init * lower) * (init * lower) * (1.0 + MARGIN),
            high: (init * upper) * (init * upper) * (1.0 - MARGIN),
            over_from: first_length_where(|d| verdicts(d).0),
            under_below: first_length_where(|d| !verdicts(d).1),
        }
    }

    #[inline(always)]
    fn surely_inside<const L: usize>(&self, squared: &Lanes<L>) -> bool {
        let mut inside = true;
        for &q2 in squared {
            inside &= (q2 > self.low) & (q2 < self.high);
        }
        inside
    }
}

/// EvoGym's verdicts for an edge of length `d` and initial length `init`: whether its
/// stress `d / init` is beyond the upper end of the band, and whether beyond the lower end
/// (with `inclusive`, an end counts as beyond).
fn beyond_band(d: f64, init: f64, (lower, upper): (f64, f64), inclusive: bool) -> (bool, bool) {
    let stress = d / init;
    if inclusive {
        (stress >= upper, stress <= lower)
    } else {
        (stress > upper, stress < lower)
    }
}

/// The least length (a double from +0 to +inf) where `test` holds, for a `test` that holds
/// at +inf and, once it holds, holds for every greater length: a binary search over the
/// doubles, whose bit patterns are ordered like their values when non-negative.
fn first_length_where(test: impl Fn(f64) -> bool) -> f64 {
    let (mut below, mut at) = (0u64, f64::INFINITY.to_bits());
    if test(0.0) {
        return 0.0;
    }
    // `test` fails at `below` and holds at `at`.
    while at - below > 1 {
        let middle = below + (at - below) / 2;
        if test(f64::from_bits(middle)) {
            at = middle;
        } else {
            below = middle;
        }
    }
    f64::from_bits(at)
}

/// What the two passes need to know about the world, computed once.
#[derive(Debug, Clone)]
pub struct ConstraintPlan {
    /// Pass A's band of every edge.
    soft: Vec<Band>,
    /// Pass B's edges in its order, each rigid voxel's four sides voxel by voxel over all
    /// objects (a side shared by two rigid voxels is visited twice, as in EvoGym), with
    /// their bands.
    rigid_sides: Vec<(usize, Band)>,
}

impl ConstraintPlan {
    /// The plan for `model`.
    pub fn new(model: &Model) -> Self {
        let soft = model
            .init_length
            .iter()
            .map(|&init| Band::new(init, (1.0 - SOFT_LIMIT, 1.0 + SOFT_LIMIT), false))
            .collect();
        let rigid_sides = model
            .objects
            .iter()
            .flat_map(|object| &object.voxels)
            .filter(|voxel| voxel.kind == VoxelType::Rigid)
            .flat_map(|voxel| voxel.edges)
            .map(|e| {
                let limits = (1.0 - RIGID_LIMIT, 1.0 + RIGID_LIMIT);
                let band = Band::new(model.init_length[e], limits, true);
                (e, band)
            })
            .collect();
        ConstraintPlan { soft, rigid_sides }
    }
}

/// `resolve_edge_constraints`: pass A on all edges from the positions before the pass,
/// then pass B sequentially on the rigid sides (ignoring the fixed flags). `edges` are the
/// edges that can move (the others join fixed points only), `incidence` their ends.
#[inline(always)]
pub fn constrain_edges<const L: usize>(
    model: &Model,
    plan: &ConstraintPlan,
    (edges, incidence): (&[Range<usize>], &Incidence),
    (x, y): (&mut [Lanes<L>], &mut [Lanes<L>]),
    (correction_x, correction_y): (&mut [Lanes<L>], &mut [Lanes<L>]),
) {
    let upper = 1.0 + SOFT_LIMIT;
    let lower = 1.0 - SOFT_LIMIT;
    for range in edges {
        gather_differences(model, range.clone(), (x, y), (correction_x, correction_y));
        for e in range.clone() {
            let (qx, qy) = (correction_x[e], correction_y[e]);
            let mut squared = [0.0; L];
            for l in 0..L {
                squared[l] = qx[l] * qx[l] + qy[l] * qy[l];
            }
            if plan.soft[e].surely_inside(&squared) {
                correction_x[e] = [0.0; L];
                correction_y[e] = [0.0; L];
                continue;
            }
            // Lanes inside the band take 0.
            let (active, magnitude) = exact_correction(
                &squared,
                model.init_length[e],
                &plan.soft[e],
                (lower, upper),
            );
            let correction = |q: &Lanes<L>| -> Lanes<L> {
                lanes(|l| {
                    if active[l] {
                        q[l] * magnitude[l] * SOFT_GAIN
                    } else {
                        0.0
                    }
                })
            };
            correction_x[e] = correction(&qx);
            correction_y[e] = correction(&qy);
        }
    }
    // Fixed points keep their place.
    incidence.sum_onto((correction_x, correction_y), (x, y), &model.fixed);

    let upper = 1.0 + RIGID_LIMIT;
    let lower = 1.0 - RIGID_LIMIT;
    for &(e, band) in &plan.rigid_sides {
        let (a, b) = (model.edge_a[e], model.edge_b[e]);
        let (xa, xb, ya, yb) = (x[a], x[b], y[a], y[b]);
        let mut qx = [0.0; L];
        let mut qy = [0.0; L];
        let mut squared = [0.0; L];
        for l in 0..L {
            qx[l] = xa[l] - xb[l];
            qy[l] = ya[l] - yb[l];
            squared[l] = qx[l] * qx[l] + qy[l] * qy[l];
        }
        if band.surely_inside(&squared) {
            continue;
        }
        // Lanes inside the band keep their positions untouched (not `+ 0.0`, which would
        // turn -0.0 into 0.0).
        let (active, magnitude) =
            exact_correction(&squared, model.init_length[e], &band, (lower, upper));
        let cx: Lanes<L> = lanes(|l| qx[l] * magnitude[l] * RIGID_GAIN);
        let cy: Lanes<L> = lanes(|l| qy[l] * magnitude[l] * RIGID_GAIN);
        x[a] = lanes(|l| if active[l] { xa[l] - cx[l] } else { xa[l] });
        y[a] = lanes(|l| if active[l] { ya[l] - cy[l] } else { ya[l] });
        x[b] = lanes(|l| if active[l] { xb[l] + cx[l] } else { xb[l] });
        y[b] = lanes(|l| if active[l] { yb[l] + cy[l] } else { yb[l] });
    }
}

/// EvoGym's exact test of one edge in every lane, from its squared length: whether its
/// stress `|q| / L0` is outside the band `(lower, upper)` (judged by the band's length
/// thresholds, which give the division's verdicts), and the magnitude of its correction,
/// `(|q| − L0·bound) / (2|q|)` with the bound it crosses. Without branches, so it
/// vectorizes; lanes inside the band compute a magnitude that is not used.
#[inline(always)]
fn exact_correction<const L: usize>(
    squared: &Lanes<L>,
    init: f64,
    band: &Band,
    (lower, upper): (f64, f64),
) -> ([bool; L], Lanes<L>) {
    let mut active = [false; L];
    let mut magnitude = [0.0; L];
    for l in 0..L {
        let dist = squared[l].sqrt();
        let (over, under) = (dist >= band.over_from, dist < band.under_below);
        let bound = if over { upper } else { lower };
        magnitude[l] = (dist - init * bound) / (dist * 2.0);
        active[l] = over | under;
    }
    (active, magnitude)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn length_thresholds_give_the_divisions_verdicts_at_and_around_every_boundary() {
        let next = |d: f64| f64::from_bits(d.to_bits() + 1);
        let previous = |d: f64| f64::from_bits(d.to_bits().saturating_sub(1));
        // The shipped voxel's side and diagonal, and scattered other lengths.
        let mut inits = vec![0.1, 0.1 * 2f64.sqrt()];
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        inits.extend((0..200).map(|_| 0.001 + uniform()));
        let mut flips = 0;
        for &init in &inits {
            for (limit, inclusive) in [(SOFT_LIMIT, false), (RIGID_LIMIT, true)] {
                let limits = (1.0 - limit, 1.0 + limit);
                let band = Band::new(init, limits, inclusive);
                let mut lengths = vec![0.0, f64::INFINITY, f64::NAN, init];
                for t in [band.over_from, band.under_below] {
                    lengths.extend([
                        previous(previous(t)),
                        previous(t),
                        t,
                        next(t),
                        next(next(t)),
                    ]);
                }
                lengths.extend((0..50).map(|_| 2.0 * init * uniform()));
                for d in lengths {
                    let by_thresholds = (d >= band.over_from, d < band.under_below);
                    assert_eq!(
                        by_thresholds,
                        beyond_band(d, init, limits, inclusive),
                        "length {d:e} of an edge of {init:e}, inclusive {inclusive}"
                    );
                }
                // The threshold is where a verdict flips.
                let (over, under) = (band.over_from, band.under_below);
                flips += usize::from(
                    beyond_band(previous(over), init, limits, inclusive).0
                        != beyond_band(over, init, limits, inclusive).0,
                );
                flips += usize::from(
                    beyond_band(previous(under), init, limits, inclusive).1
                        != beyond_band(under, init, limits, inclusive).1,
                );
            }
        }
        assert_eq!(flips, inits.len() * 4);
    }
}

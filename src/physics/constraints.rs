//! Position-based edge-length limits (spec §5.3), for `L` worlds in lockstep.
//!
//! Both passes only act on edges whose stress `|q| / L0` is outside a band. Most edges are
//! well inside it, and deciding that needs neither the square root nor the division: the
//! squared length against the band's squared ends, with a margin of 1e-9 that dwarfs every
//! rounding of the exact test, settles it. Edges near or outside the band take the exact
//! test, with EvoGym's arithmetic, so the result is the same bit for bit.

use std::ops::Range;

use super::springs::{gather_differences, Incidence};
use super::{lanes, Lanes};
use crate::world::{Model, VoxelType};

/// Pass A limit: every edge within ±25 % of its initial length.
const SOFT_LIMIT: f64 = 0.25;
/// Pass A correction gain.
const SOFT_GAIN: f64 = 0.8;
/// Pass B limit: sides of rigid voxels within ±3 %.
const RIGID_LIMIT: f64 = 0.03;
/// Pass B correction gain.
const RIGID_GAIN: f64 = 0.5;
/// Relative margin of the squared-length shortcut.
const MARGIN: f64 = 1e-9;

/// Squared lengths strictly between `low` and `high` are surely inside an edge's band.
#[derive(Debug, Clone, Copy)]
pub struct Band {
    low: f64,
    high: f64,
}

impl Band {
    fn new(init: f64, lower: f64, upper: f64) -> Self {
        Band {
            low: (init * lower) * (init * lower) * (1.0 + MARGIN),
            high: (init * upper) * (init * upper) * (1.0 - MARGIN),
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
            .map(|&init| Band::new(init, 1.0 - SOFT_LIMIT, 1.0 + SOFT_LIMIT))
            .collect();
        let rigid_sides = model
            .objects
            .iter()
            .flat_map(|object| &object.voxels)
            .filter(|voxel| voxel.kind == VoxelType::Rigid)
            .flat_map(|voxel| voxel.edges)
            .map(|e| {
                let band = Band::new(model.init_length[e], 1.0 - RIGID_LIMIT, 1.0 + RIGID_LIMIT);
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
            let (active, magnitude) =
                exact_correction(&squared, model.init_length[e], (lower, upper), false);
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
    incidence.sum_onto(
        (correction_x, correction_y),
        (x, y),
        false,
        Some(&model.fixed),
    );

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
            exact_correction(&squared, model.init_length[e], (lower, upper), true);
        let cx: Lanes<L> = lanes(|l| qx[l] * magnitude[l] * RIGID_GAIN);
        let cy: Lanes<L> = lanes(|l| qy[l] * magnitude[l] * RIGID_GAIN);
        x[a] = lanes(|l| if active[l] { xa[l] - cx[l] } else { xa[l] });
        y[a] = lanes(|l| if active[l] { ya[l] - cy[l] } else { ya[l] });
        x[b] = lanes(|l| if active[l] { xb[l] + cx[l] } else { xb[l] });
        y[b] = lanes(|l| if active[l] { yb[l] + cy[l] } else { yb[l] });
    }
}

/// EvoGym's exact test of one edge in every lane, from its squared length: whether its
/// stress `|q| / L0` is outside the band `(lower, upper)` (with `inclusive`, at its ends
/// too), and the magnitude of its correction, `(|q| − L0·bound) / (2|q|)` with the bound it
/// crosses. Without branches, so it vectorizes; lanes inside the band compute a magnitude
/// that is not used.
#[inline(always)]
fn exact_correction<const L: usize>(
    squared: &Lanes<L>,
    init: f64,
    (lower, upper): (f64, f64),
    inclusive: bool,
) -> ([bool; L], Lanes<L>) {
    let mut active = [false; L];
    let mut magnitude = [0.0; L];
    for l in 0..L {
        let dist = squared[l].sqrt();
        let stress = dist / init;
        let (over, under) = if inclusive {
            (stress >= upper, stress <= lower)
        } else {
            (stress > upper, stress < lower)
        };
        let bound = if over { upper } else { lower };
        magnitude[l] = (dist - init * bound) / (dist * 2.0);
        active[l] = over | under;
    }
    (active, magnitude)
}

//! Springs: the per-substep rest-length update (docs/physics.md §4.2) and the spring forces
//! (docs/physics.md §5.1).

use std::ops::Range;

use super::constants::CONVERGENCE;
use super::{lanes, Lanes};
use crate::world::Model;

/// The rest lengths a spring-force pass uses.
pub enum RestLengths<'a, const L: usize> {
    /// These, as they are.
    Fixed(&'a [Lanes<L>]),
    /// `update_actuators` first, in the same pass: every edge's rest length becomes its
    /// current length moved 0.6 % toward its goal (for unactuated edges the goal is the
    /// initial length). EvoGym measures the lengths for that at the substep's start, and
    /// its first RK4 stage measures the same positions again: one measure serves both.
    Update {
        /// Each edge's goal length.
        goal: &'a [Lanes<L>],
        /// The rest lengths, overwritten.
        rest: &'a mut [Lanes<L>],
    },
}

/// For every movable point, the movable edges that end at it in edge order: first those it
/// is the `a` end of, then those it is the `b` end of. EvoGym sums spring forces with two
/// indexed passes over the edges (`F_a -= f` for all edges, then `F_b += f`), so a point's
/// force is exactly `0 − f(a-edges in order) + f(b-edges in order)`: summing down this
/// list, in a register, gives the same bits without the passes' stores and reloads.
#[derive(Debug, Clone)]
pub struct Incidence {
    /// The movable points.
    points: Vec<usize>,
    /// `edges[starts[i]..starts[i + 1]]` end at `points[i]`, the first `a_ends[i]` at `a`.
    starts: Vec<usize>,
    a_ends: Vec<usize>,
    edges: Vec<usize>,
    /// The movable edges in chunks, in order, each with the points (indices into
    /// `points`, listed in `ready`) whose last edge it holds.
    chunks: Vec<(Range<usize>, Range<usize>)>,
    ready: Vec<usize>,
}

/// Edge × lane values per chunk of [`spring_forces`]: few, so that the out-of-order core
/// overlaps one chunk's square roots and divisions with the loads and sums around them,
/// yet enough for the chunk's flat loop to run at full vector width (chosen by measurement:
/// docs/performance.md §6).
const CHUNK_VALUES: usize = 32;

impl Incidence {
    /// The incidence of `edges` on `points` (both movable, as ranges), for forces of
    /// `lanes` lanes.
    pub fn new(
        model: &Model,
        points: &[Range<usize>],
        edges: &[Range<usize>],
        lanes: usize,
    ) -> Self {
        let points: Vec<usize> = points.iter().cloned().flatten().collect();
        let mut slot = vec![usize::MAX; model.point_count()];
        for (i, &p) in points.iter().enumerate() {
            slot[p] = i;
        }
        // Edge order is kept within each list: edges are visited in order.
        let (mut a_side, mut b_side) = (
            vec![Vec::new(); points.len()],
            vec![Vec::new(); points.len()],
        );
        for e in edges.iter().cloned().flatten() {
            a_side[slot[model.edge_a[e]]].push(e);
            b_side[slot[model.edge_b[e]]].push(e);
        }
        let mut incidence = Incidence {
            points,
            starts: vec![0],
            a_ends: Vec::new(),
            edges: Vec::new(),
            chunks: Vec::new(),
            ready: Vec::new(),
        };
        for (a, b) in a_side.into_iter().zip(b_side) {
            incidence.a_ends.push(a.len());
            incidence.edges.extend(a);
            incidence.edges.extend(b);
            incidence.starts.push(incidence.edges.len());
        }
        incidence.schedule(edges, (CHUNK_VALUES / lanes.max(1)).max(1));
        incidence
    }

    /// Cuts `edges` into chunks of `size` and lists with each chunk the points whose last
    /// edge it holds (a point without edges goes with the first).
    fn schedule(&mut self, edges: &[Range<usize>], size: usize) {
        let mut chunks: Vec<Range<usize>> = edges
            .iter()
            .flat_map(|range| {
                let end = range.end;
                range
                    .clone()
                    .step_by(size)
                    .map(move |start| start..(start + size).min(end))
            })
            .collect();
        if chunks.is_empty() {
            chunks.push(0..0);
        }
        let mut ready: Vec<Vec<usize>> = vec![Vec::new(); chunks.len()];
        for i in 0..self.points.len() {
            let last = self.edges[self.starts[i]..self.starts[i + 1]].iter().max();
            let chunk = last.map_or(0, |e| {
                chunks
                    .iter()
                    .position(|c| c.contains(e))
                    .expect("the chunks cover every movable edge")
            });
            ready[chunk].push(i);
        }
        for (range, points) in chunks.into_iter().zip(ready) {
            let start = self.ready.len();
            self.ready.extend(points);
            self.chunks.push((range, start..self.ready.len()));
        }
    }

    /// For every listed point `p` not `fixed`: `out[p] −= values of its a-edges in order,
    /// then += values of its b-edges in order`: EvoGym's two indexed passes over the edges
    /// (`out_a -= v` for all edges, then `out_b += v`), summed in a register.
    #[inline(always)]
    pub fn sum_onto<const L: usize>(
        &self,
        values: (&[Lanes<L>], &[Lanes<L>]),
        (out_x, out_y): (&mut [Lanes<L>], &mut [Lanes<L>]),
        fixed: &[bool],
    ) {
        for (i, &p) in self.points.iter().enumerate() {
            if !fixed[p] {
                (out_x[p], out_y[p]) = self.sum_at(i, values, (out_x[p], out_y[p]));
            }
        }
    }

    /// `start` minus the values of listed point `i`'s a-edges, plus those of its b-edges,
    /// in order (see [`Incidence::sum_onto`]).
    #[inline(always)]
    fn sum_at<const L: usize>(
        &self,
        i: usize,
        (values_x, values_y): (&[Lanes<L>], &[Lanes<L>]),
        (mut sum_x, mut sum_y): (Lanes<L>, Lanes<L>),
    ) -> (Lanes<L>, Lanes<L>) {
        let list = &self.edges[self.starts[i]..self.starts[i + 1]];
        let (minus, plus) = list.split_at(self.a_ends[i]);
        for &e in minus {
            let (v_x, v_y) = (values_x[e], values_y[e]);
            sum_x = lanes(|l| sum_x[l] - v_x[l]);
            sum_y = lanes(|l| sum_y[l] - v_y[l]);
        }
        for &e in plus {
            let (v_x, v_y) = (values_x[e], values_y[e]);
            sum_x = lanes(|l| sum_x[l] + v_x[l]);
            sum_y = lanes(|l| sum_y[l] + v_y[l]);
        }
        (sum_x, sum_y)
    }
}

/// Takes each movable point's spring force as soon as it is summed.
pub trait ForceSink<const L: usize> {
    /// The sum of point `p`'s spring forces, x and y, every lane. Called once per movable
    /// point, after the last chunk that reads its position.
    fn take(&mut self, p: usize, force: (Lanes<L>, Lanes<L>));
}

/// Hands `sink` the sum of every movable point's spring forces, as EvoGym's indexed Eigen
/// updates sum them (see [`Incidence`]), with the rest lengths `rest` says. The edges go
/// in chunks: a gather per edge, one flat pass over the chunk's edges × lanes, which
/// vectorizes, then the sums of the points the chunk completes, each handed on at once:
/// the sink's work on them can overlap the next chunk's square roots and divisions.
#[inline(always)]
pub fn spring_forces<const L: usize>(
    model: &Model,
    incidence: &Incidence,
    (x, y): (&[Lanes<L>], &[Lanes<L>]),
    mut rest: RestLengths<'_, L>,
    stiffness: &[Lanes<L>],
    (edge_fx, edge_fy): (&mut [Lanes<L>], &mut [Lanes<L>]),
    sink: &mut impl ForceSink<L>,
) {
    for (range, ready) in &incidence.chunks {
        gather_differences(model, range.clone(), (x, y), (edge_fx, edge_fy));
        let qx = edge_fx[range.clone()].as_flattened_mut();
        let qy = edge_fy[range.clone()].as_flattened_mut();
        let k = stiffness[range.clone()].as_flattened();
        match &mut rest {
            RestLengths::Fixed(rest) => {
                let rest = rest[range.clone()].as_flattened();
                for ((qx, qy), (&r, &k)) in qx.iter_mut().zip(qy).zip(rest.iter().zip(k)) {
                    let dist = (*qx * *qx + *qy * *qy).sqrt();
                    let magnitude = (dist - r) * k / dist;
                    *qx *= magnitude;
                    *qy *= magnitude;
                }
            }
            RestLengths::Update { goal, rest } => {
                let goal = goal[range.clone()].as_flattened();
                let rest = rest[range.clone()].as_flattened_mut();
                let params = rest.iter_mut().zip(goal).zip(k);
                for ((qx, qy), ((r, &goal), &k)) in qx.iter_mut().zip(qy).zip(params) {
                    let dist = (*qx * *qx + *qy * *qy).sqrt();
                    *r = dist + (goal - dist) * CONVERGENCE;
                    let magnitude = (dist - *r) * k / dist;
                    *qx *= magnitude;
                    *qy *= magnitude;
                }
            }
        }
        for &i in &incidence.ready[ready.clone()] {
            let zero = ([0.0; L], [0.0; L]);
            let force = incidence.sum_at(i, (edge_fx, edge_fy), zero);
            sink.take(incidence.points[i], force);
        }
    }
}

/// `q = p_a − p_b` of every edge in `edges`, all lanes.
#[inline(always)]
pub fn gather_differences<const L: usize>(
    model: &Model,
    edges: Range<usize>,
    (x, y): (&[Lanes<L>], &[Lanes<L>]),
    (qx, qy): (&mut [Lanes<L>], &mut [Lanes<L>]),
) {
    for e in edges {
        let (a, b) = (model.edge_a[e], model.edge_b[e]);
        let (xa, xb, ya, yb) = (x[a], x[b], y[a], y[b]);
        qx[e] = lanes(|l| xa[l] - xb[l]);
        qy[e] = lanes(|l| ya[l] - yb[l]);
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::world::{json, Scene};

    /// The Ubot, a fixed floor and a loose block, loaded in that order (robots first, then
    /// by name): the movable points and edges come in two ranges, the floor's between them.
    fn two_movers() -> Model {
        let world = json::parse_str(
            r#"{"grid_width": 12, "grid_height": 4, "objects": {
                "a_floor": {"indices": [0,1,2,3,4,5,6,7,8,9,10,11],
                  "types": [5,5,5,5,5,5,5,5,5,5,5,5],
                  "neighbors": {"0":[1],"1":[0,2],"2":[1,3],"3":[2,4],"4":[3,5],"5":[4,6],
                    "6":[5,7],"7":[6,8],"8":[7,9],"9":[8,10],"10":[9,11],"11":[10]}},
                "b_block": {"indices": [20, 21, 32, 33], "types": [2, 1, 2, 2],
                  "neighbors": {"20":[21,32],"21":[20,33],"32":[20,33],"33":[21,32]}}}}"#,
            Path::new("two_movers.json"),
        )
        .expect("the test world parses");
        let robot_file = Path::new("robots/ubot.json");
        let robot = crate::world::read_objects(robot_file).expect("the shipped Ubot loads");
        let scene = Scene::assemble(
            Path::new("two_movers.json"),
            world,
            robot_file,
            robot,
            (3, 1),
        )
        .expect("the test scene assembles");
        Model::build(&scene)
    }

    #[test]
    fn each_movable_point_is_summed_once_after_the_chunk_with_its_last_edge() {
        let model = two_movers();
        let (points, edges) = model.dynamic_ranges();
        assert_eq!(edges.len(), 2, "the floor's edges lie between the movers'");
        let lanes = 8;
        let incidence = Incidence::new(&model, &points, &edges, lanes);
        // The chunks are the movable edges in order, none longer than its share.
        let chunked: Vec<usize> = incidence
            .chunks
            .iter()
            .flat_map(|(c, _)| c.clone())
            .collect();
        let movable: Vec<usize> = edges.iter().cloned().flatten().collect();
        assert_eq!(chunked, movable);
        assert!(incidence
            .chunks
            .iter()
            .all(|(c, _)| c.len() * lanes <= CHUNK_VALUES));
        // Every movable point once, once all its edges are done.
        let mut seen = vec![0; model.point_count()];
        for (done, (_, ready)) in incidence.chunks.iter().enumerate() {
            let done_edges: Vec<usize> = incidence.chunks[..=done]
                .iter()
                .flat_map(|(c, _)| c.clone())
                .collect();
            for &i in &incidence.ready[ready.clone()] {
                let p = incidence.points[i];
                seen[p] += 1;
                let own = movable
                    .iter()
                    .filter(|&&e| model.edge_a[e] == p || model.edge_b[e] == p);
                assert!(own.clone().count() > 0, "point {p} has springs");
                assert!(own.into_iter().all(|e| done_edges.contains(e)), "point {p}");
            }
        }
        for p in 0..model.point_count() {
            let is_movable = points.iter().any(|r| r.contains(&p));
            assert_eq!(seen[p], usize::from(is_movable), "point {p}");
        }
    }
}

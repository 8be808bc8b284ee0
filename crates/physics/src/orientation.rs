//! EvoGym's `object_orientation_at_time` (simulator 2.2.5): an object's rotation since time 0,
//! from its points now and then, in the simulator's own arithmetic (its sums in Eigen's
//! orders, its truncated π), so that every task observing an orientation gets EvoGym's bits.
//! The angle comes from `f64::acos`, which is the platform's libm: bit-exact with EvoGym's
//! wheels where both use glibc's correctly rounded `acos` (Linux on x86-64; tested there).

/// π as EvoGym's orientation code writes it, truncated: its results depend on this value.
#[allow(clippy::approx_constant)]
const EVOGYM_PI: f64 = 3.1415926;

/// The sum of a row of a 2 x n matrix in the order Eigen's row-wise reduction takes
/// (the centres of `object_orientation_at_time`): the first value, then blocks of four
/// added as `(a + b) + (c + d)`, then the rest one by one.
fn row_sum(values: &[f64]) -> f64 {
    let Some((&first, _)) = values.split_first() else {
        return 0.0;
    };
    let n = values.len();
    let blocks_end = (n - 1) & !3;
    let mut total = first;
    let mut i = 1;
    while i < blocks_end {
        total += (values[i] + values[i + 1]) + (values[i + 2] + values[i + 3]);
        i += 4;
    }
    for &v in &values[i..] {
        total += v;
    }
    total
}

/// The sum of a vector in the order Eigen's vectorized reduction takes with SSE2 (two
/// packets of two lanes, as the compiled simulator does): lanes `j mod 4` summed apart,
/// the packets added, a last whole packet added, the two lanes added, then the remainder.
fn vector_sum(values: &[f64]) -> f64 {
    let n = values.len();
    if n < 4 {
        return values.iter().fold(0.0, |total, v| total + v);
    }
    let (mut a, mut b) = ([values[0], values[1]], [values[2], values[3]]);
    let pairs_end = n / 4 * 4;
    let packets_end = n / 2 * 2;
    let mut i = 4;
    while i < pairs_end {
        a = [a[0] + values[i], a[1] + values[i + 1]];
        b = [b[0] + values[i + 2], b[1] + values[i + 3]];
        i += 4;
    }
    a = [a[0] + b[0], a[1] + b[1]];
    if packets_end > pairs_end {
        a = [a[0] + values[pairs_end], a[1] + values[pairs_end + 1]];
    }
    let mut total = a[0] + a[1];
    for &v in &values[packets_end..] {
        total += v;
    }
    total
}

/// EvoGym's `object_orientation_at_time` (simulator 2.2.5), from the object's points now and
/// at time 0 (internal units): both sets centred on their means, per point the angle between
/// the two unit vectors weighted by its distance from the first set's centre, mirrored to
/// `2 · 3.1415926 − angle` when the summed cross products are positive
/// (tests/reference/walker_v0.md). The sums are taken in Eigen's orders ([`row_sum`],
/// [`vector_sum`]), which makes the result EvoGym's to the bit, also at time 0, where the
/// rounding decides which dot products exceed 1.
pub fn orientation((nx, ny): (&[f64], &[f64]), (ox, oy): (&[f64], &[f64])) -> f64 {
    let n = nx.len() as f64;
    let (cnx, cny) = (row_sum(nx) / n, row_sum(ny) / n);
    let (cox, coy) = (row_sum(ox) / n, row_sum(oy) / n);
    let count = nx.len();
    let (mut angles, mut weights, mut crosses) = (
        Vec::with_capacity(count),
        Vec::with_capacity(count),
        Vec::with_capacity(count),
    );
    for i in 0..count {
        let (ax, ay) = (nx[i] - cnx, ny[i] - cny);
        let (bx, by) = (ox[i] - cox, oy[i] - coy);
        let (ma, mb) = ((ax * ax + ay * ay).sqrt(), (bx * bx + by * by).sqrt());
        let (ax, ay, bx, by) = (ax / ma, ay / ma, bx / mb, by / mb);
        let mut dot = ax * bx + ay * by;
        if ma * mb < 1e-7 || dot > 1.0 {
            dot = 0.99999;
        }
        if dot < -1.0 {
            dot = -0.99999;
        }
        angles.push(dot.acos() * mb);
        weights.push(mb);
        crosses.push(ax * by - ay * bx);
    }
    let angle = vector_sum(&angles) / vector_sum(&weights);
    if vector_sum(&crosses) > 0.0 {
        2.0 * EVOGYM_PI - angle
    } else {
        angle
    }
}

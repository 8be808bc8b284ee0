//! Trajectory tracing: drive a robot with a table of actions and record its points, the
//! layout of EvoGym's reference files (`t,x0..,y0..`). Used by `spikewalk trace`.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::physics::Simulation;
use crate::world::Model;

/// Problems with an actions table or an output file.
#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    /// Reading or writing failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The actions table is malformed or does not fit the robot.
    #[error("{}: {message}", path.display())]
    Actions {
        /// The file.
        path: PathBuf,
        /// What is wrong (row, column).
        message: String,
    },
}

/// Reads an actions table: header `t,a0..a{n-1}`, row t = the action before step t -> t+1.
pub fn read_actions(path: &Path, actuator_count: usize) -> Result<Vec<Vec<f64>>, TraceError> {
    let bad = |message: String| TraceError::Actions {
        path: path.to_path_buf(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|source| TraceError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header = reader
        .headers()
        .map_err(|e| bad(format!("cannot read the header: {e}")))?
        .clone();
    let expected: Vec<String> = std::iter::once("t".to_owned())
        .chain((0..actuator_count).map(|i| format!("a{i}")))
        .collect();
    if header.iter().collect::<Vec<_>>() != expected {
        return Err(bad(format!(
            "the header is `{}` but the robot has {actuator_count} actuators, so it must be `{}`",
            header.iter().collect::<Vec<_>>().join(","),
            expected.join(",")
        )));
    }
    let mut rows = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let line = i + 2;
        let record = record.map_err(|e| bad(format!("line {line}: {e}")))?;
        let t: u64 = record[0].parse().map_err(|_| {
            bad(format!(
                "line {line}: t {:?} is not a step number",
                &record[0]
            ))
        })?;
        if t != i as u64 {
            return Err(bad(format!(
                "line {line}: expected t = {i}, found {t} (rows must be t = 0, 1, 2, ...)"
            )));
        }
        let values = record
            .iter()
            .skip(1)
            .enumerate()
            .map(|(a, v)| {
                let value: f64 = v
                    .parse()
                    .map_err(|_| bad(format!("line {line}: a{a} = {v:?} is not a number")))?;
                if value.is_finite() {
                    Ok(value)
                } else {
                    Err(bad(format!("line {line}: a{a} = {v} is not finite")))
                }
            })
            .collect::<Result<Vec<f64>, _>>()?;
        rows.push(values);
    }
    Ok(rows)
}

/// One recorded state: the robot's x and y (voxel units), in point order.
pub type PositionRow = (Vec<f64>, Vec<f64>);

/// Runs `steps` steps with `actions[t]` set before step t (no actions for a passive robot)
/// and returns the robot's positions for t = 0..=steps, as `(xs, ys)` per row.
pub fn trace(
    sim: &mut Simulation,
    actions: &[Vec<f64>],
    steps: usize,
) -> Result<Vec<PositionRow>, crate::physics::PhysicsError> {
    let n = sim.robot_point_count();
    let mut rows = Vec::with_capacity(steps + 1);
    let record = |sim: &Simulation| {
        let (mut xs, mut ys) = (vec![0.0; n], vec![0.0; n]);
        sim.robot_positions(&mut xs, &mut ys);
        (xs, ys)
    };
    rows.push(record(sim));
    for t in 0..steps {
        if let Some(action) = actions.get(t).filter(|_| !sim.actuators().is_empty()) {
            sim.set_action(action)?;
        }
        sim.step();
        rows.push(record(sim));
    }
    Ok(rows)
}

/// Writes a trajectory as CSV: `t,x0..x{N-1},y0..y{N-1}`, floats round-trip exact.
pub fn write_trajectory(out: &mut impl Write, rows: &[PositionRow]) -> std::io::Result<()> {
    let n = rows.first().map(|r| r.0.len()).unwrap_or(0);
    let mut header = String::from("t");
    for axis in ["x", "y"] {
        for i in 0..n {
            header.push_str(&format!(",{axis}{i}"));
        }
    }
    writeln!(out, "{header}")?;
    for (t, (xs, ys)) in rows.iter().enumerate() {
        let mut line = t.to_string();
        for v in xs.iter().chain(ys) {
            line.push(',');
            line.push_str(&format!("{v:?}"));
        }
        writeln!(out, "{line}")?;
    }
    Ok(())
}

/// Writes the whole world's edge table in the layout of EvoGym's reference
/// (`edge,a,b,init_length_eq,spring_const,on_surface`, floats as C's `%.17g`).
pub fn write_edges(out: &mut impl Write, model: &Model) -> std::io::Result<()> {
    writeln!(out, "edge,a,b,init_length_eq,spring_const,on_surface")?;
    for e in 0..model.edge_count() {
        writeln!(
            out,
            "{e},{},{},{},{},{}",
            model.edge_a[e],
            model.edge_b[e],
            format_g17(model.init_length[e]),
            format_g17(model.stiffness[e]),
            u8::from(model.on_surface[e])
        )?;
    }
    Ok(())
}

/// C's `%.17g`: 17 significant digits, trailing zeros removed.
pub fn format_g17(value: f64) -> String {
    if value == 0.0 || !value.is_finite() {
        return format!("{value}");
    }
    let scientific = format!("{value:.16e}");
    let (mantissa, exponent) = scientific.split_once('e').unwrap_or((&scientific, "0"));
    let exponent: i32 = exponent.parse().unwrap_or(0);
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_owned()
        } else {
            s
        }
    };
    if !(-4..17).contains(&exponent) {
        let sign = if exponent < 0 { '-' } else { '+' };
        format!("{}e{sign}{:02}", trim(mantissa.to_owned()), exponent.abs())
    } else {
        let decimals = (16 - exponent).max(0) as usize;
        trim(format!("{value:.decimals$}"))
    }
}

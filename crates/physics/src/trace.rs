//! Trajectory tracing: drive a robot with a table of actions and record its points, the
//! layout of EvoGym's reference files (`t,x0..,y0..`). Used by `spikewalk trace`.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::limits::MAX_STEPS;
use crate::step_ranges::StepRanges;
use crate::world::Model;
use crate::{PhysicsError, Simulation};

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
    /// More steps than [`MAX_STEPS`].
    #[error("{steps} steps is more than the limit of {MAX_STEPS} (limits::MAX_STEPS)")]
    TooManySteps {
        /// The steps asked for.
        steps: usize,
    },
    /// The simulation refused an action.
    #[error(transparent)]
    Physics(#[from] PhysicsError),
}

/// Reads an actions table: header `t,a0..a{n-1}`, row t = the action before step t -> t+1.
pub fn read_actions(path: &Path, actuator_count: usize) -> Result<Vec<Vec<f64>>, TraceError> {
    let text = std::fs::read_to_string(path).map_err(|source| TraceError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_actions(&text, path, actuator_count)
}

/// Parses an actions table's text (see [`read_actions`]); `path` names it in errors.
pub fn parse_actions(
    text: &str,
    path: &Path,
    actuator_count: usize,
) -> Result<Vec<Vec<f64>>, TraceError> {
    let bad = |message: String| TraceError::Actions {
        path: path.to_path_buf(),
        message,
    };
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
            "the header is `{}` but the robot has {}, so it must be `{}`",
            header.iter().collect::<Vec<_>>().join(","),
            actuators(actuator_count),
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
    if rows.is_empty() {
        return Err(bad(
            "the table has a header but no rows; give one row of actions per step".into(),
        ));
    }
    Ok(rows)
}

/// "1 actuator", "8 actuators".
pub fn actuators(count: usize) -> String {
    match count {
        1 => "1 actuator".to_owned(),
        _ => format!("{count} actuators"),
    }
}

/// The header an actions table for `actuator_count` actuators needs: `t,a0..a7`, `t,a0`.
pub fn actions_header(actuator_count: usize) -> String {
    match actuator_count {
        0 => "t".to_owned(),
        1 => "t,a0".to_owned(),
        n => format!("t,a0..a{}", n - 1),
    }
}

/// Refuses a trace longer than [`MAX_STEPS`].
pub fn check_steps(steps: usize) -> Result<(), TraceError> {
    if steps > MAX_STEPS {
        return Err(TraceError::TooManySteps { steps });
    }
    Ok(())
}

/// Runs `steps` steps with `actions[t]` set before step t (no actions for a passive robot)
/// and hands the robot's positions after t steps to `row(t, xs, ys)` (voxel units, point
/// order), for t = 0..=steps, as they are computed: nothing is kept, however long the
/// trace. Returns the steps (t -> t + 1) that EvoGym's self-collision test aborted, in which
/// the robot does not move.
pub fn trace(
    sim: &mut Simulation,
    actions: &[Vec<f64>],
    steps: usize,
    mut row: impl FnMut(usize, &[f64], &[f64]) -> Result<(), TraceError>,
) -> Result<StepRanges, TraceError> {
    check_steps(steps)?;
    let n = sim.robot_point_count();
    let (mut xs, mut ys) = (vec![0.0; n], vec![0.0; n]);
    sim.robot_positions(&mut xs, &mut ys);
    row(0, &xs, &ys)?;
    let mut self_collisions = StepRanges::new();
    for t in 0..steps {
        if let Some(action) = actions.get(t).filter(|_| !sim.actuators().is_empty()) {
            sim.set_action(action)?;
        }
        if sim.step().self_collision {
            self_collisions.push(t);
        }
        sim.robot_positions(&mut xs, &mut ys);
        row(t + 1, &xs, &ys)?;
    }
    Ok(self_collisions)
}

/// Writes the header of a trajectory CSV for `point_count` points: `t,x0..x{N-1},y0..y{N-1}`.
pub fn write_trajectory_header(out: &mut impl Write, point_count: usize) -> std::io::Result<()> {
    let mut header = String::from("t");
    for axis in ["x", "y"] {
        for i in 0..point_count {
            header.push_str(&format!(",{axis}{i}"));
        }
    }
    writeln!(out, "{header}")
}

/// Writes one trajectory row, `t` then the xs and ys, floats round-trip exact.
pub fn write_trajectory_row(
    out: &mut impl Write,
    t: usize,
    xs: &[f64],
    ys: &[f64],
) -> std::io::Result<()> {
    let mut line = t.to_string();
    for v in xs.iter().chain(ys) {
        line.push(',');
        line.push_str(&format!("{v:?}"));
    }
    writeln!(out, "{line}")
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

//! `spikewalk trace`: run a robot through a table of actions and write its trajectory.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::Args;

use spikewalk_engine::physics::Simulation;
use spikewalk_engine::trace;
use spikewalk_engine::world::Scene;

/// Arguments of `spikewalk trace`.
#[derive(Debug, Args)]
pub struct TraceArgs {
    /// World file (EvoGym JSON), e.g. robots/platform.json.
    #[arg(long, value_name = "FILE")]
    pub world: PathBuf,
    /// Robot file (EvoGym JSON with one object), e.g. robots/ubot.json.
    #[arg(long, value_name = "FILE")]
    pub robot: PathBuf,
    /// World voxel of the robot's bounding-box bottom-left cell, e.g. 3,1.
    #[arg(long, value_name = "X,Y", value_parser = parse_at, allow_hyphen_values = true)]
    pub at: (i64, i64),
    /// Actions CSV: header t,a0..a{n-1}; row t is the action set before step t -> t+1,
    /// in EvoGym's actuator order. May be omitted for a robot without actuators.
    #[arg(long, value_name = "FILE.csv")]
    pub actions: Option<PathBuf>,
    /// Number of steps (30 substeps each), at most 1000000000 [default: the number of action
    /// rows]. Rows are written as they are computed, so any length fits in memory.
    #[arg(long, value_name = "N")]
    pub steps: Option<usize>,
    /// Output CSV: t,x0..x{N-1},y0..y{N-1} for t = 0..steps, robot points in voxel units.
    #[arg(long, value_name = "FILE.csv")]
    pub out: PathBuf,
    /// Also write the whole world's edge table (edge,a,b,init_length_eq,spring_const,on_surface).
    #[arg(long, value_name = "FILE.csv")]
    pub edges: Option<PathBuf>,
}

/// Parses `X,Y` into two integers.
pub fn parse_at(text: &str) -> Result<(i64, i64), String> {
    let (x, y) = text
        .split_once(',')
        .ok_or_else(|| format!("expected X,Y (two integers), found {text:?}"))?;
    let number = |s: &str| {
        s.trim()
            .parse::<i64>()
            .map_err(|_| format!("expected X,Y (two integers), found {text:?}"))
    };
    Ok((number(x)?, number(y)?))
}

/// Refuses outputs that would overwrite an input or each other.
fn check_outputs(args: &TraceArgs) -> anyhow::Result<()> {
    let mut outputs = vec![("--out", &args.out)];
    if let Some(edges) = &args.edges {
        outputs.push(("--edges", edges));
    }
    let mut inputs = vec![("--world", &args.world), ("--robot", &args.robot)];
    if let Some(actions) = &args.actions {
        inputs.push(("--actions", actions));
    }
    for (i, (flag, path)) in outputs.iter().enumerate() {
        let others = outputs[..i].iter().chain(&inputs);
        if let Some((other, _)) = others.into_iter().find(|(_, p)| same_file(path, p)) {
            bail!(
                "{flag} {} is also {other}: the file would be overwritten; choose another name",
                path.display()
            );
        }
    }
    Ok(())
}

/// Whether `a` and `b` name one file: the same file on disk, or the same path.
fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => {
            let normal = |p: &Path| -> PathBuf {
                p.components()
                    .filter(|c| !matches!(c, std::path::Component::CurDir))
                    .collect()
            };
            normal(a) == normal(b)
        }
    }
}

/// Runs the command.
pub fn run(args: TraceArgs) -> anyhow::Result<()> {
    check_outputs(&args)?;
    let scene = Scene::load(&args.world, &args.robot, args.at)?;
    let mut sim = Simulation::from_scene(&scene);
    let actuators = sim.actuators().len();
    let actions = match (&args.actions, actuators) {
        (Some(path), _) => trace::read_actions(path, actuators)?,
        (None, 0) => Vec::new(),
        (None, n) => bail!(
            "the robot has {}: give their actions with --actions FILE.csv (header {})",
            trace::actuators(n),
            trace::actions_header(n)
        ),
    };
    let steps = match (args.steps, actuators) {
        (Some(steps), 0) => steps,
        (None, 0) if args.actions.is_none() => {
            bail!("the robot has no actuators and no --actions file: say how long with --steps N")
        }
        (Some(steps), _) if steps > actions.len() => bail!(
            "--steps {steps} asks for more steps than the {} rows of {}",
            actions.len(),
            args.actions
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default()
        ),
        (Some(steps), _) => steps,
        (None, _) => actions.len(),
    };
    trace::check_steps(steps).context("--steps")?;
    if let Some(path) = &args.edges {
        write_file(path, |out| trace::write_edges(out, sim.model()))?;
    }
    let file =
        File::create(&args.out).with_context(|| format!("cannot create {}", args.out.display()))?;
    let mut out = BufWriter::new(file);
    let write_error = |source| trace::TraceError::Io {
        path: args.out.clone(),
        source,
    };
    trace::write_trajectory_header(&mut out, sim.robot_point_count()).map_err(write_error)?;
    // Rows go out as they are computed, so memory does not grow with --steps.
    let self_collisions = trace::trace(&mut sim, &actions, steps, |t, xs, ys| {
        trace::write_trajectory_row(&mut out, t, xs, ys).map_err(write_error)
    })?;
    out.flush().map_err(write_error)?;
    if let Some(note) = super::self_collision_note(&self_collisions, steps) {
        eprintln!("{note}");
    }
    Ok(())
}

fn write_file(
    path: &PathBuf,
    write: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> anyhow::Result<()> {
    let file = File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    let mut out = BufWriter::new(file);
    write(&mut out)
        .and_then(|()| out.flush())
        .with_context(|| format!("cannot write {}", path.display()))
}

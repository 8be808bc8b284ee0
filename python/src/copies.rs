//! What the objects that step many copies of a world share (`SimBatch`, `VecEnv`): the
//! memory check made before anything is allocated, and the threads they step on.

use pyo3::exceptions::{PyMemoryError, PyValueError};
use pyo3::prelude::*;

use spikewalk_engine::world::Model;

/// Most memory the copies of one batch or vector may take by estimate: 16 GiB.
const MAX_COPIES_MEMORY: u64 = 16 << 30;

/// The estimated state of one copy of `model`, bytes.
pub fn state_bytes(model: &Model) -> u64 {
    ((model.point_count() * 24 + model.edge_count() * 8) * 8) as u64
}

/// Refuses `copies` copies that would need `needed` bytes, beyond the limit.
pub fn check_memory(needed: u64, copies: usize) -> PyResult<()> {
    if needed > MAX_COPIES_MEMORY {
        return Err(PyMemoryError::new_err(format!(
            "{copies} copies of this world would need about {}, more than the limit of \
             {}; use fewer copies",
            spikewalk_engine::numeric::bytes(needed),
            spikewalk_engine::numeric::bytes(MAX_COPIES_MEMORY)
        )));
    }
    Ok(())
}

/// The threads `copies` copies are stepped on when `threads` are asked for (at least 1;
/// more than the cores or the copies cannot run at once), with their pool when more than
/// one.
pub fn thread_pool(copies: usize, threads: usize) -> PyResult<(usize, Option<rayon::ThreadPool>)> {
    if threads == 0 {
        return Err(PyValueError::new_err("threads must be at least 1"));
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = threads.min(copies).min(cores);
    if threads == 1 {
        return Ok((1, None));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| PyValueError::new_err(format!("cannot start threads: {e}")))?;
    Ok((threads, Some(pool)))
}

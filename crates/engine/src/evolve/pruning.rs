//! The paper's pruning of unfit evolution threads (docs/optimizer.md §8.3): a population
//! that has found nothing below the threshold continues from a copy of a fit population's
//! optimizer under a fresh generator, derived from the run seed, the population and the
//! generation alone, so that a pruned run is as reproducible as any other.

use super::error::EvolveError;
use super::population::Population;
use crate::config::PruningConfig;
use crate::optim::RngMode;
use crate::runs::PruneRecord;

/// Tells pruning's streams from the populations' own (docs/optimizer.md §8.3).
const PRUNING_STREAM: u64 = 0x5052_554E_4544_0000;

/// The seed of the generator population `index` continues with when it is pruned after
/// generation `generation` of a run with base seed `base_seed`: derived from those three
/// alone, so a pruned run is as reproducible as any other.
pub fn pruning_seed(base_seed: u64, index: usize, generation: usize) -> u64 {
    let mode = RngMode::default();
    let population = mode.derive_seed(base_seed ^ PRUNING_STREAM, index as u64);
    mode.derive_seed(population, generation as u64)
}

/// Prunes `populations` after `generation`, once `pruning.after` generations are complete
/// (`completed` of them are): every population whose best so far is not below the
/// threshold continues from a copy of a fit population's optimizer under a fresh generator
/// (populations whose optimizer has stopped take no part). The donors are the fit
/// populations, fittest first (lowest best so far, ties to the lower index), taken
/// round-robin by the pruned ones in index order. Nothing happens while no population is
/// fit. A pruned population keeps its own best so far, counters and files; it is pruned
/// again after a later generation if it has still found nothing below the threshold.
pub(super) fn prune(
    populations: &mut [Population],
    pruning: PruningConfig,
    base_seed: u64,
    completed: usize,
    generation: usize,
) -> Result<Vec<PruneRecord>, EvolveError> {
    if completed < pruning.after {
        return Ok(Vec::new());
    }
    let threshold = pruning.threshold;
    let (mut donors, pruned): (Vec<usize>, Vec<usize>) = (0..populations.len())
        .filter(|&slot| populations[slot].stopped.is_none())
        .partition(|&slot| populations[slot].best_so_far() < threshold);
    donors.sort_by(|&a, &b| {
        let (a, b) = (&populations[a], &populations[b]);
        a.best_so_far()
            .total_cmp(&b.best_so_far())
            .then(a.index.cmp(&b.index))
    });
    if donors.is_empty() {
        return Ok(Vec::new());
    }
    let mut records = Vec::new();
    for (k, &slot) in pruned.iter().enumerate() {
        let donor = &populations[donors[k % donors.len()]];
        let index = populations[slot].index;
        let seed = pruning_seed(base_seed, index, generation);
        let optimizer =
            donor
                .optimizer
                .copy_reseeded(seed)
                .map_err(|source| EvolveError::Optimizer {
                    population: index,
                    source,
                })?;
        let record = PruneRecord {
            generation,
            population: index,
            best: populations[slot].best_so_far(),
            donor: donor.index,
            donor_best: donor.best_so_far(),
            seed,
        };
        populations[slot].optimizer = optimizer;
        records.push(record);
    }
    Ok(records)
}

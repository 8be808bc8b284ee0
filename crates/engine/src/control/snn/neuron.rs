//! The leaky integrate-and-fire neuron ("SpikyNode", docs/control.md §1).

use super::homeostasis::{Homeostasis, HomeostasisMode};
use super::SnnError;

/// Number of recent fires the duty cycle looks at; also its divisor.
pub const FIRE_RING_CAPACITY: usize = 10;

/// The last [`FIRE_RING_CAPACITY`] fire values of a neuron, oldest overwritten.
#[derive(Debug, Clone, Default)]
pub struct FireRing {
    fires: [u8; FIRE_RING_CAPACITY],
    len: usize,
    next: usize,
    ones: usize,
}

impl FireRing {
    /// Appends one fire value (0 or 1), dropping the oldest once full.
    pub fn push(&mut self, fire: u8) {
        if self.len == FIRE_RING_CAPACITY {
            self.ones -= usize::from(self.fires[self.next]);
        } else {
            self.len += 1;
        }
        self.fires[self.next] = fire;
        self.ones += usize::from(fire);
        self.next = (self.next + 1) % FIRE_RING_CAPACITY;
    }

    /// Fraction of spikes, always divided by the full capacity (also while not yet full).
    pub fn duty(&self) -> f64 {
        self.ones as f64 / FIRE_RING_CAPACITY as f64
    }

    /// Number of fire values held (at most the capacity).
    pub fn len(&self) -> usize {
        self.len
    }

    /// True before the first push.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Forgets every fire value.
    pub fn clear(&mut self) {
        *self = Self::default();
    }
}

/// What one neuron update produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NeuronOutput {
    /// 1.0 on a spike, else 0.0.
    pub spike: f64,
    /// The membrane level after the update: 0.0 after a spike, else the integrated level.
    pub level_after_reset: f64,
}

/// A leaky integrate-and-fire neuron with a fixed number of inputs.
///
/// Weights are stored as loaded, i.e. already made non-negative; the threshold keeps its sign.
#[derive(Debug, Clone)]
pub struct SpikyNode {
    weights: Vec<f64>,
    threshold: f64,
    level: f64,
    decay: f64,
    ring: FireRing,
    /// The last update's level before its reset, and whether it fired.
    last_level: f64,
    last_fire: u8,
    /// Whether the updates are logged (only `run --log-csv` reads the logs; an episode
    /// otherwise keeps the current state alone, whatever its length).
    logging: bool,
    level_log: Vec<f64>,
    fire_log: Vec<u8>,
    duty_log: Vec<f64>,
    high_duty_adjustments: usize,
    low_duty_adjustments: usize,
}

impl SpikyNode {
    /// A neuron with `input_count` zero weights, threshold 0 and spike decay `decay`.
    pub fn new(input_count: usize, decay: f64) -> Self {
        Self {
            weights: vec![0.0; input_count],
            threshold: 0.0,
            level: 0.0,
            decay,
            ring: FireRing::default(),
            last_level: 0.0,
            last_fire: 0,
            logging: false,
            level_log: Vec::new(),
            fire_log: Vec::new(),
            duty_log: Vec::new(),
            high_duty_adjustments: 0,
            low_duty_adjustments: 0,
        }
    }

    /// Number of genes this neuron takes: its weights, then its threshold.
    pub fn gene_count(&self) -> usize {
        self.weights.len() + 1
    }

    /// Loads `[w_0, …, w_{m−1}, theta]`, taking |w_i| and theta as is, and resets all state.
    pub fn load(&mut self, genes: &[f64]) -> Result<(), SnnError> {
        if genes.len() != self.gene_count() {
            return Err(SnnError::GeneCount {
                expected: self.gene_count(),
                found: genes.len(),
            });
        }
        let (weights, threshold) = genes.split_at(self.weights.len());
        for (weight, gene) in self.weights.iter_mut().zip(weights) {
            *weight = gene.abs();
        }
        self.threshold = threshold[0];
        self.reset_state();
        Ok(())
    }

    /// Zeroes the level, empties the fire ring, the logs and the adjustment counters; keeps
    /// the weights and the threshold.
    pub fn reset_state(&mut self) {
        self.level = 0.0;
        self.ring.clear();
        self.last_level = 0.0;
        self.last_fire = 0;
        self.level_log.clear();
        self.fire_log.clear();
        self.duty_log.clear();
        self.high_duty_adjustments = 0;
        self.low_duty_adjustments = 0;
    }

    /// Logs every update from now on (level, fire, duty), for [`level_log`](Self::level_log)
    /// and the others; off by default.
    pub fn set_logging(&mut self, on: bool) {
        self.logging = on;
    }

    /// Reserves room in the logs for `updates` more updates, so updating does not allocate
    /// (nothing without logging).
    pub fn reserve_logs(&mut self, updates: usize) {
        if self.logging {
            self.level_log.reserve(updates);
            self.fire_log.reserve(updates);
            self.duty_log.reserve(updates);
        }
    }

    /// One update (docs/control.md §1): decay, integrate, log the level, fire at
    /// `level >= theta`, log the duty.
    pub fn update(&mut self, inputs: &[f64]) -> Result<NeuronOutput, SnnError> {
        if inputs.len() != self.weights.len() {
            return Err(SnnError::InputCount {
                expected: self.weights.len(),
                found: inputs.len(),
            });
        }
        self.level *= 1.0 - self.decay;
        // The weighted sum is formed first and then added, as the published code does.
        let mut weighted_sum = 0.0;
        for (&input, &weight) in inputs.iter().zip(&self.weights) {
            weighted_sum += input * weight;
        }
        self.level += weighted_sum;
        self.last_level = self.level;
        let fire = if self.level >= self.threshold {
            self.level = 0.0;
            1
        } else {
            0
        };
        self.last_fire = fire;
        self.ring.push(fire);
        if self.logging {
            self.level_log.push(self.last_level);
            self.fire_log.push(fire);
            self.duty_log.push(self.ring.duty());
        }
        Ok(NeuronOutput {
            spike: f64::from(fire),
            level_after_reset: self.level,
        })
    }

    /// Applies the duty-cycle rule of docs/control.md §10 to this neuron once, using its
    /// current duty. The level is left alone.
    pub fn apply_homeostasis(&mut self, rule: &Homeostasis) {
        let duty = self.duty();
        let [low, high] = rule.band;
        let eta = rule.rate;
        let too_high = duty > high;
        let too_low = duty < low;
        if !too_high && !too_low {
            return;
        }
        match rule.mode {
            HomeostasisMode::Homeostatic => {
                // Too busy: weaken the inputs and raise the threshold; too quiet: the opposite.
                let step = eta * self.threshold.abs();
                if too_high {
                    self.scale_weights(1.0 - eta);
                    self.threshold += step;
                } else {
                    self.scale_weights(1.0 + eta);
                    self.threshold -= step;
                }
            }
            HomeostasisMode::PaperLiteral => {
                let factor = if too_high { 1.0 + eta } else { 1.0 - eta };
                self.scale_weights(factor);
                self.threshold *= factor;
            }
        }
        if too_high {
            self.high_duty_adjustments += 1;
        } else {
            self.low_duty_adjustments += 1;
        }
    }

    fn scale_weights(&mut self, factor: f64) {
        for weight in &mut self.weights {
            *weight *= factor;
        }
    }

    /// Duty cycle of the last [`FIRE_RING_CAPACITY`] updates (0.0 before any update).
    pub fn duty(&self) -> f64 {
        self.ring.duty()
    }

    /// The effective (non-negative) input weights.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// The firing threshold (the paper's "bias").
    pub fn threshold(&self) -> f64 {
        self.threshold
    }

    /// The current membrane level.
    pub fn level(&self) -> f64 {
        self.level
    }

    /// The spike decay d.
    pub fn decay(&self) -> f64 {
        self.decay
    }

    /// The last update's level before its reset (0 before the first).
    pub fn last_level(&self) -> f64 {
        self.last_level
    }

    /// Whether the last update fired (0 before the first).
    pub fn last_fire(&self) -> u8 {
        self.last_fire
    }

    /// The level of every logged update, before its reset (empty without logging).
    pub fn level_log(&self) -> &[f64] {
        &self.level_log
    }

    /// Fire value (0/1) of every logged update.
    pub fn fire_log(&self) -> &[u8] {
        &self.fire_log
    }

    /// Duty cycle after every logged update.
    pub fn duty_log(&self) -> &[f64] {
        &self.duty_log
    }

    /// How often homeostasis acted because the duty was above the band (this episode).
    pub fn high_duty_adjustments(&self) -> usize {
        self.high_duty_adjustments
    }

    /// How often homeostasis acted because the duty was below the band (this episode).
    pub fn low_duty_adjustments(&self) -> usize {
        self.low_duty_adjustments
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_keeps_only_the_last_ten_fires() {
        let mut ring = FireRing::default();
        for _ in 0..10 {
            ring.push(1);
        }
        assert_eq!(ring.duty(), 1.0);
        for _ in 0..3 {
            ring.push(0);
        }
        assert_eq!(ring.len(), FIRE_RING_CAPACITY);
        assert_eq!(ring.duty(), 0.7);
    }
}

//! A layer of spiking neurons that all read the same input vector (docs/control.md §2).

use super::neuron::SpikyNode;
use super::SnnError;

/// An ordered list of neurons sharing one input vector, with its output vector kept in place
/// so updating allocates nothing.
#[derive(Debug, Clone)]
pub struct SpikyLayer {
    neurons: Vec<SpikyNode>,
    outputs: Vec<f64>,
}

impl SpikyLayer {
    /// `size` neurons with `input_count` inputs each and spike decay `decay`.
    pub fn new(size: usize, input_count: usize, decay: f64) -> Self {
        Self {
            neurons: (0..size)
                .map(|_| SpikyNode::new(input_count, decay))
                .collect(),
            outputs: vec![0.0; size],
        }
    }

    /// Number of genes the layer takes (every neuron's weights and threshold).
    pub fn gene_count(&self) -> usize {
        self.neurons.iter().map(SpikyNode::gene_count).sum()
    }

    /// Loads the layer's genes, neuron after neuron, and resets all state.
    pub fn load(&mut self, genes: &[f64]) -> Result<(), SnnError> {
        if genes.len() != self.gene_count() {
            return Err(SnnError::GeneCount {
                expected: self.gene_count(),
                found: genes.len(),
            });
        }
        let mut rest = genes;
        for neuron in &mut self.neurons {
            let (own, tail) = rest.split_at(neuron.gene_count());
            neuron.load(own)?;
            rest = tail;
        }
        self.outputs.fill(0.0);
        Ok(())
    }

    /// Updates the neurons in index order and returns their 0/1 outputs.
    pub fn update(&mut self, inputs: &[f64]) -> Result<&[f64], SnnError> {
        for (output, neuron) in self.outputs.iter_mut().zip(&mut self.neurons) {
            *output = neuron.update(inputs)?.spike;
        }
        Ok(&self.outputs)
    }

    /// The neurons, in index order.
    pub fn neurons(&self) -> &[SpikyNode] {
        &self.neurons
    }

    /// The neurons, mutable (for resets, log reservations and homeostasis).
    pub fn neurons_mut(&mut self) -> &mut [SpikyNode] {
        &mut self.neurons
    }

    /// The outputs of the last update.
    pub fn outputs(&self) -> &[f64] {
        &self.outputs
    }
}

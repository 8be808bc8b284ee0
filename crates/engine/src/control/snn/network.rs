//! The spiking network ("SpikyNet"): hidden layers and one output neuron, and its genome
//! layout (docs/control.md §2, §2.1).

use std::fmt;

use super::homeostasis::Homeostasis;
use super::layer::SpikyLayer;
use super::neuron::SpikyNode;
use super::SnnError;

/// The shape shared by all networks of a controller: inputs per network and hidden sizes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NetworkShape {
    input_count: usize,
    hidden_sizes: Vec<usize>,
}

impl NetworkShape {
    /// A shape with `input_count ≥ 1` inputs and hidden layers of the given sizes (each ≥ 1;
    /// an empty list connects the output neuron to the inputs directly).
    pub fn new(input_count: usize, hidden_sizes: &[usize]) -> Result<Self, SnnError> {
        if input_count == 0 {
            return Err(SnnError::NoInputs);
        }
        if let Some(layer) = hidden_sizes.iter().position(|&size| size == 0) {
            return Err(SnnError::EmptyHiddenLayer { layer });
        }
        Ok(Self {
            input_count,
            hidden_sizes: hidden_sizes.to_vec(),
        })
    }

    /// Inputs per network.
    pub fn input_count(&self) -> usize {
        self.input_count
    }

    /// Hidden layer sizes, input side first.
    pub fn hidden_sizes(&self) -> &[usize] {
        &self.hidden_sizes
    }

    /// Number of inputs each neuron of `layer` reads.
    pub fn layer_input_count(&self, layer: LayerId) -> usize {
        let index = match layer {
            LayerId::Hidden(index) => index,
            LayerId::Output => self.hidden_sizes.len(),
        };
        match index {
            0 => self.input_count,
            _ => self.hidden_sizes[index - 1],
        }
    }

    /// Genes per network, P in docs/control.md §2.1:
    /// `(I + 1)·h_1 + (h_1 + 1)·h_2 + … + (h_L + 1)`.
    pub fn genes_per_network(&self) -> usize {
        let mut genes = 0;
        let mut previous = self.input_count;
        for &size in &self.hidden_sizes {
            genes += (previous + 1) * size;
            previous = size;
        }
        genes + previous + 1
    }

    /// Neurons per network: all hidden neurons and the output neuron.
    pub fn neurons_per_network(&self) -> usize {
        self.hidden_sizes.iter().sum::<usize>() + 1
    }

    /// The neurons of one network in genome order, with the offset of each neuron's first gene.
    pub fn neuron_layout(&self) -> Vec<NeuronSlot> {
        let mut slots = Vec::with_capacity(self.neurons_per_network());
        let mut offset = 0;
        let layers = (0..self.hidden_sizes.len())
            .map(|index| (LayerId::Hidden(index), self.hidden_sizes[index]))
            .chain(std::iter::once((LayerId::Output, 1)));
        for (layer, size) in layers {
            let input_count = self.layer_input_count(layer);
            for neuron in 0..size {
                slots.push(NeuronSlot {
                    layer,
                    neuron,
                    first_gene: offset,
                    input_count,
                });
                offset += input_count + 1;
            }
        }
        slots
    }

    /// What gene `offset` (within one network) means, or `None` past the network's genes.
    pub fn gene_role(&self, offset: usize) -> Option<GeneRole> {
        self.neuron_layout().into_iter().find_map(|slot| {
            let local = offset.checked_sub(slot.first_gene)?;
            let parameter = match local {
                l if l < slot.input_count => NeuronParameter::Weight(l),
                l if l == slot.input_count => NeuronParameter::Threshold,
                _ => return None,
            };
            Some(GeneRole {
                layer: slot.layer,
                neuron: slot.neuron,
                parameter,
            })
        })
    }

    /// Offsets (within one network) of the threshold genes, ascending.
    pub fn threshold_offsets(&self) -> Vec<usize> {
        self.neuron_layout()
            .iter()
            .map(|slot| slot.first_gene + slot.input_count)
            .collect()
    }

    /// Length of the whole genome: one network per actuator, G = N_act · P.
    pub fn genome_len(&self, actuator_count: usize) -> usize {
        actuator_count * self.genes_per_network()
    }

    /// Indices of every threshold gene of the whole genome, ascending.
    pub fn threshold_gene_indices(&self, actuator_count: usize) -> Vec<usize> {
        let per_network = self.genes_per_network();
        let offsets = self.threshold_offsets();
        (0..actuator_count)
            .flat_map(|network| {
                offsets
                    .iter()
                    .map(move |offset| network * per_network + offset)
            })
            .collect()
    }
}

/// A layer of a network: hidden layer `l` (0 reads the inputs) or the output layer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LayerId {
    /// Hidden layer with this index.
    Hidden(usize),
    /// The single output neuron.
    Output,
}

impl fmt::Display for LayerId {
    /// The published log names: `hidden0`, `hidden1`, …, `output`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LayerId::Hidden(index) => write!(f, "hidden{index}"),
            LayerId::Output => f.write_str("output"),
        }
    }
}

/// Where a neuron's genes sit inside its network's slice of the genome.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NeuronSlot {
    /// The neuron's layer.
    pub layer: LayerId,
    /// The neuron's index within its layer.
    pub neuron: usize,
    /// Offset of its first weight gene within the network.
    pub first_gene: usize,
    /// Its number of weights (its threshold follows them).
    pub input_count: usize,
}

/// Which parameter of which neuron a gene sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GeneRole {
    /// The neuron's layer.
    pub layer: LayerId,
    /// The neuron's index within its layer.
    pub neuron: usize,
    /// Which of its parameters.
    pub parameter: NeuronParameter,
}

/// A neuron parameter set by one gene.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NeuronParameter {
    /// The weight of input `i` (stored as |gene|).
    Weight(usize),
    /// The threshold (stored as is).
    Threshold,
}

/// One spiking network: hidden layers in order, then one output neuron.
#[derive(Debug, Clone)]
pub struct SpikyNet {
    shape: NetworkShape,
    hidden: Vec<SpikyLayer>,
    output: SpikyNode,
    homeostasis: Homeostasis,
    updates: usize,
}

impl SpikyNet {
    /// A network of `shape` whose hidden neurons decay by `hidden_decay` and whose output
    /// neuron decays by `output_decay` (docs/control.md §7: they differ in the published
    /// code's quirk).
    pub fn new(
        shape: &NetworkShape,
        hidden_decay: f64,
        output_decay: f64,
        homeostasis: Homeostasis,
    ) -> Self {
        let hidden = (0..shape.hidden_sizes.len())
            .map(|index| {
                let input_count = shape.layer_input_count(LayerId::Hidden(index));
                SpikyLayer::new(shape.hidden_sizes[index], input_count, hidden_decay)
            })
            .collect();
        let output = SpikyNode::new(shape.layer_input_count(LayerId::Output), output_decay);
        Self {
            shape: shape.clone(),
            hidden,
            output,
            homeostasis,
            updates: 0,
        }
    }

    /// The network's shape.
    pub fn shape(&self) -> &NetworkShape {
        &self.shape
    }

    /// Loads one network's genes (layout docs/control.md §2.1) and resets all neuron state
    /// and logs.
    pub fn load(&mut self, genes: &[f64]) -> Result<(), SnnError> {
        let expected = self.shape.genes_per_network();
        if genes.len() != expected {
            return Err(SnnError::GeneCount {
                expected,
                found: genes.len(),
            });
        }
        let mut rest = genes;
        for layer in &mut self.hidden {
            let (own, tail) = rest.split_at(layer.gene_count());
            layer.load(own)?;
            rest = tail;
        }
        self.output.load(rest)?;
        self.updates = 0;
        Ok(())
    }

    /// Logs every neuron's updates from now on (off by default).
    pub fn set_logging(&mut self, on: bool) {
        for layer in &mut self.hidden {
            for neuron in layer.neurons_mut() {
                neuron.set_logging(on);
            }
        }
        self.output.set_logging(on);
    }

    /// Reserves log room for `updates` more control updates in every neuron.
    pub fn reserve_logs(&mut self, updates: usize) {
        for layer in &mut self.hidden {
            for neuron in layer.neurons_mut() {
                neuron.reserve_logs(updates);
            }
        }
        self.output.reserve_logs(updates);
    }

    /// One control update: each hidden layer reads the previous one's output of this same
    /// update, the output neuron reads the last hidden layer. Returns the output spike.
    pub fn update(&mut self, inputs: &[f64]) -> Result<f64, SnnError> {
        let mut current = inputs;
        for layer in &mut self.hidden {
            current = layer.update(current)?;
        }
        let spike = self.output.update(current)?.spike;
        if self.homeostasis.checks_after(self.updates) {
            for layer in &mut self.hidden {
                for neuron in layer.neurons_mut() {
                    neuron.apply_homeostasis(&self.homeostasis);
                }
            }
            self.output.apply_homeostasis(&self.homeostasis);
        }
        self.updates += 1;
        Ok(spike)
    }

    /// Number of control updates since the last load.
    pub fn updates(&self) -> usize {
        self.updates
    }

    /// The hidden layers, input side first.
    pub fn hidden_layers(&self) -> &[SpikyLayer] {
        &self.hidden
    }

    /// The output neuron.
    pub fn output(&self) -> &SpikyNode {
        &self.output
    }

    /// Every neuron in genome order, with its layer and index within the layer.
    pub fn neurons(&self) -> impl Iterator<Item = (LayerId, usize, &SpikyNode)> {
        let hidden = self.hidden.iter().enumerate().flat_map(|(index, layer)| {
            layer
                .neurons()
                .iter()
                .enumerate()
                .map(move |(neuron, node)| (LayerId::Hidden(index), neuron, node))
        });
        hidden.chain(std::iter::once((LayerId::Output, 0, &self.output)))
    }

    /// The effective parameters in genome layout: weights as stored (non-negative) and the
    /// thresholds, including any homeostatic changes of this episode.
    pub fn parameters(&self) -> Vec<f64> {
        let mut genes = Vec::with_capacity(self.shape.genes_per_network());
        for (_, _, neuron) in self.neurons() {
            genes.extend_from_slice(neuron.weights());
            genes.push(neuron.threshold());
        }
        genes
    }
}

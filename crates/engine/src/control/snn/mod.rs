//! Spiking controllers: the LIF neuron, layers, networks and the per-actuator controller
//! (docs/control.md §1–§3, §7, §10, §11).

pub mod controller;
pub mod homeostasis;
pub mod layer;
pub mod network;
pub mod neuron;

pub use controller::{
    log_bytes, SnnController, SnnInput, SnnSettings, LOG_BYTES_PER_NEURON_UPDATE,
};
pub use homeostasis::{Homeostasis, HomeostasisMode};
pub use layer::SpikyLayer;
pub use network::{GeneRole, LayerId, NetworkShape, NeuronParameter, NeuronSlot, SpikyNet};
pub use neuron::{FireRing, NeuronOutput, SpikyNode, FIRE_RING_CAPACITY};

/// Shape and size errors of the spiking network building blocks.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SnnError {
    /// A neuron was fed an input vector of the wrong length.
    #[error("neuron has {expected} input weights but was fed {found} inputs")]
    InputCount {
        /// Inputs the neuron was built for.
        expected: usize,
        /// Inputs it received.
        found: usize,
    },
    /// A neuron, layer or network was given the wrong number of genes.
    #[error("expected {expected} genes, found {found}")]
    GeneCount {
        /// Genes the part takes.
        expected: usize,
        /// Genes it was given.
        found: usize,
    },
    /// A network needs at least one input.
    #[error("a network needs at least one input")]
    NoInputs,
    /// Hidden layers must not be empty.
    #[error("hidden layer {layer} has size 0; every hidden layer needs at least one neuron")]
    EmptyHiddenLayer {
        /// Index of the empty layer in `hidden_sizes`.
        layer: usize,
    },
}

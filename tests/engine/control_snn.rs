//! The spiking neuron, network and genome layout
//! (docs/control.md §1, §2, §7, §10, §11, §13).

use crate::support::control::{f64s, reference, seeded_genome, snn_settings};
use spikewalk_engine::control::snn::{
    Homeostasis, HomeostasisMode, LayerId, NetworkShape, NeuronParameter, SnnError, SpikyNet,
    SpikyNode,
};
use spikewalk_engine::control::{
    ControlError, Controller, SnnController, SnnInput, REST_ACTION, SPIKE_ACTION,
};

const WORKED_EXAMPLE: &str = "control_worked_example.json";

fn corners_shape() -> NetworkShape {
    NetworkShape::new(2, &[2]).unwrap()
}

struct Trace {
    levels: [Vec<f64>; 3],
    spikes: [Vec<u8>; 3],
    duties: [Vec<f64>; 3],
    actions: Vec<f64>,
}

/// Runs the worked example through one network and returns its per-neuron logs.
fn run_worked_example(hidden_decay: f64, output_decay: f64) -> Trace {
    let example = reference(WORKED_EXAMPLE);
    let mut network = SpikyNet::new(
        &corners_shape(),
        hidden_decay,
        output_decay,
        Homeostasis::default(),
    );
    network.set_logging(true);
    network.load(&f64s(&example["genome"])).unwrap();
    let mut actions = Vec::new();
    for inputs in example["inputs"].as_array().unwrap() {
        let spike = network.update(&f64s(inputs)).unwrap();
        actions.push(if spike == 1.0 {
            SPIKE_ACTION
        } else {
            REST_ACTION
        });
    }
    let neurons: Vec<&SpikyNode> = network.neurons().map(|(_, _, neuron)| neuron).collect();
    let pick = |f: &dyn Fn(&SpikyNode) -> Vec<f64>| [f(neurons[0]), f(neurons[1]), f(neurons[2])];
    let levels = pick(&|n| n.level_log().to_vec());
    let duties = pick(&|n| n.duty_log().to_vec());
    let spikes = [
        neurons[0].fire_log().to_vec(),
        neurons[1].fire_log().to_vec(),
        neurons[2].fire_log().to_vec(),
    ];
    Trace {
        levels,
        spikes,
        duties,
        actions,
    }
}

fn assert_close(found: &[f64], expected: &[f64], tolerance: f64, what: &str) {
    assert_eq!(found.len(), expected.len(), "{what}: length");
    for (update, (f, e)) in found.iter().zip(expected).enumerate() {
        assert!(
            (f - e).abs() <= tolerance,
            "{what} at update {update}: found {f}, expected {e}"
        );
    }
}

const NEURONS: [&str; 3] = ["h0", "h1", "out"];

/// Runs the worked example with the given decays and checks every neuron's levels against
/// the named level table (one per neuron: h0, h1, out), and the spikes, duties and actions,
/// which do not depend on the decay.
fn check_worked_example(hidden_decay: f64, output_decay: f64, level_tables: [&str; 3]) {
    let example = reference(WORKED_EXAMPLE);
    let tolerance = example["values_rounded_to"].as_f64().unwrap();
    let trace = run_worked_example(hidden_decay, output_decay);
    for (k, name) in NEURONS.iter().enumerate() {
        let expected = f64s(&example[level_tables[k]][name]);
        assert_close(
            &trace.levels[k],
            &expected,
            tolerance,
            &format!("{name} level"),
        );
        let expected_spikes: Vec<u8> = f64s(&example["spikes"][name])
            .iter()
            .map(|&s| s as u8)
            .collect();
        assert_eq!(trace.spikes[k], expected_spikes, "{name} spikes");
        assert_close(&trace.duties[k], &f64s(&example["duty"][name]), 1e-12, name);
    }
    assert_eq!(trace.actions, f64s(&example["actions"]));
}

const PAPER_LEVELS: &str = "levels_decay_0.1";
const HEAD_LEVELS: &str = "levels_decay_0.01";

#[test]
fn worked_example_with_paper_decay_matches_spec_neuron_by_neuron() {
    check_worked_example(0.1, 0.1, [PAPER_LEVELS; 3]);
}

#[test]
fn worked_example_with_head_decay_changes_levels_but_not_spikes() {
    check_worked_example(0.01, 0.01, [HEAD_LEVELS; 3]);
}

#[test]
fn head_output_decay_quirk_mixes_hidden_paper_levels_with_output_head_levels() {
    check_worked_example(0.1, 0.01, [PAPER_LEVELS, PAPER_LEVELS, HEAD_LEVELS]);
}

#[test]
fn worked_example_genome_loads_to_the_spec_effective_parameters() {
    let example = reference(WORKED_EXAMPLE);
    let genome = f64s(&example["genome"]);
    let mut network = SpikyNet::new(&corners_shape(), 0.1, 0.1, Homeostasis::default());
    network.load(&genome).unwrap();
    let effective = network.parameters();
    let expected_effective: Vec<f64> = ["h0", "h1", "out"]
        .iter()
        .flat_map(|name| {
            let neuron = &example["effective"][name];
            let mut genes = f64s(&neuron["weights"]);
            genes.push(neuron["threshold"].as_f64().unwrap());
            genes
        })
        .collect();
    assert_eq!(effective, expected_effective);
}

#[test]
fn neuron_fires_when_level_equals_threshold() {
    let mut neuron = SpikyNode::new(1, 0.1);
    neuron.set_logging(true);
    neuron.load(&[1.0, 2.0]).unwrap();
    let output = neuron.update(&[2.0]).unwrap();
    assert_eq!(output.spike, 1.0);
    assert_eq!(output.level_after_reset, 0.0);
    assert_eq!(neuron.level_log(), &[2.0]);
}

#[test]
fn neuron_below_threshold_keeps_its_level_and_returns_it() {
    let mut neuron = SpikyNode::new(1, 0.5);
    neuron.set_logging(true);
    neuron.load(&[1.0, 10.0]).unwrap();
    neuron.update(&[4.0]).unwrap();
    let output = neuron.update(&[1.0]).unwrap();
    assert_eq!(output.spike, 0.0);
    assert_eq!(output.level_after_reset, 4.0 * 0.5 + 1.0);
    assert_eq!(neuron.level(), output.level_after_reset);
}

#[test]
fn abs_applies_to_weights_but_not_to_the_threshold() {
    let mut neuron = SpikyNode::new(2, 0.1);
    neuron.load(&[-0.5, 0.25, -0.75]).unwrap();
    assert_eq!(neuron.weights(), &[0.5, 0.25]);
    assert_eq!(neuron.threshold(), -0.75);
    // A negative threshold with zero input: 0 >= −0.75 fires every update.
    assert_eq!(neuron.update(&[0.0, 0.0]).unwrap().spike, 1.0);
}

#[test]
fn duty_divides_by_ten_before_the_ring_is_full() {
    let mut neuron = SpikyNode::new(1, 0.0);
    neuron.set_logging(true);
    assert_eq!(neuron.duty(), 0.0, "duty before any update");
    neuron.load(&[1.0, 0.5]).unwrap();
    neuron.update(&[1.0]).unwrap();
    assert_eq!(neuron.duty(), 0.1);
    neuron.update(&[1.0]).unwrap();
    assert_eq!(neuron.duty(), 0.2);
}

#[test]
fn duty_counts_only_the_last_ten_updates() {
    let mut neuron = SpikyNode::new(1, 1.0);
    neuron.set_logging(true);
    neuron.load(&[1.0, 0.5]).unwrap();
    for _ in 0..12 {
        neuron.update(&[1.0]).unwrap();
    }
    assert_eq!(neuron.duty(), 1.0);
    for _ in 0..4 {
        neuron.update(&[0.0]).unwrap();
    }
    assert_eq!(neuron.duty(), 0.6);
    assert_eq!(neuron.duty_log().len(), 16);
}

#[test]
fn neuron_rejects_an_input_vector_of_the_wrong_length() {
    let mut neuron = SpikyNode::new(2, 0.1);
    assert_eq!(
        neuron.update(&[1.0]),
        Err(SnnError::InputCount {
            expected: 2,
            found: 1
        })
    );
    assert!(
        neuron.load(&[1.0, 2.0]).is_err(),
        "2 genes for a 2-input neuron"
    );
}

#[test]
fn genes_per_network_follow_the_length_formula() {
    // (inputs, hidden sizes, P) worked out by hand from docs/control.md §2.1.
    let cases: [(usize, &[usize], usize); 7] = [
        (2, &[2], 9),
        (7, &[2], 19),
        (2, &[], 3),
        (7, &[], 8),
        (2, &[3], 13),
        (2, &[3, 4], 30),
        (7, &[4, 4, 2], 32 + 20 + 10 + 3),
    ];
    for (inputs, hidden, expected) in cases {
        let shape = NetworkShape::new(inputs, hidden).unwrap();
        assert_eq!(
            shape.genes_per_network(),
            expected,
            "I = {inputs}, hidden {hidden:?}"
        );
        // Every gene is consumed by exactly one neuron parameter.
        let network = SpikyNet::new(&shape, 0.1, 0.1, Homeostasis::default());
        let consumed: usize = network.neurons().map(|(_, _, n)| n.gene_count()).sum();
        assert_eq!(consumed, expected);
    }
}

#[test]
fn ubot_genome_lengths_are_72_for_corners_and_152_for_all_dist() {
    let corners = [[0, 1, 2, 3]; 8];
    for (input, expected) in [(SnnInput::Corners, 72), (SnnInput::AllDist, 152)] {
        let settings = snn_settings(input, true);
        let controller = SnnController::new(&corners, 4, settings).unwrap();
        assert_eq!(controller.genome_len(), expected, "{input:?}");
    }
}

#[test]
fn genome_of_the_wrong_length_is_rejected_with_both_lengths() {
    let corners = [[0, 1, 2, 3]; 8];
    let settings = snn_settings(SnnInput::AllDist, false);
    let mut controller = SnnController::new(&corners, 4, settings).unwrap();
    let xs = [0.0, 1.0, 0.0, 1.0];
    let ys = [1.0, 1.0, 0.0, 0.0];
    let err = controller.reset(&vec![0.0; 72], &xs, &ys).unwrap_err();
    let ControlError::GenomeLength(mismatch) = &err else {
        panic!("expected a length error, got {err}");
    };
    assert_eq!((mismatch.expected, mismatch.found), (152, 72));
    let message = err.to_string();
    for needed in ["72", "152", "all_dist", "hidden_sizes"] {
        assert!(
            message.contains(needed),
            "`{needed}` missing from: {message}"
        );
    }
}

#[test]
fn genome_layout_round_trips_through_the_networks() {
    // Positive genes survive abs unchanged, so loading and reading back must give the genome.
    let shape = NetworkShape::new(7, &[3, 2]).unwrap();
    let per_network = shape.genes_per_network();
    let actuators = 3;
    let genome: Vec<f64> = seeded_genome(actuators * per_network, 11)
        .iter()
        .map(|g| g.abs() + 0.01)
        .collect();
    let mut read_back = Vec::new();
    for genes in genome.chunks(per_network) {
        let mut network = SpikyNet::new(&shape, 0.1, 0.1, Homeostasis::default());
        network.load(genes).unwrap();
        read_back.extend(network.parameters());
    }
    assert_eq!(read_back, genome);
}

#[test]
fn gene_roles_follow_the_nine_gene_table() {
    let shape = corners_shape();
    let expected = [
        (LayerId::Hidden(0), 0, NeuronParameter::Weight(0)),
        (LayerId::Hidden(0), 0, NeuronParameter::Weight(1)),
        (LayerId::Hidden(0), 0, NeuronParameter::Threshold),
        (LayerId::Hidden(0), 1, NeuronParameter::Weight(0)),
        (LayerId::Hidden(0), 1, NeuronParameter::Weight(1)),
        (LayerId::Hidden(0), 1, NeuronParameter::Threshold),
        (LayerId::Output, 0, NeuronParameter::Weight(0)),
        (LayerId::Output, 0, NeuronParameter::Weight(1)),
        (LayerId::Output, 0, NeuronParameter::Threshold),
    ];
    for (offset, (layer, neuron, parameter)) in expected.into_iter().enumerate() {
        let role = shape.gene_role(offset).unwrap();
        assert_eq!(
            (role.layer, role.neuron, role.parameter),
            (layer, neuron, parameter)
        );
    }
    assert!(shape.gene_role(9).is_none());
    assert_eq!(shape.threshold_offsets(), vec![2, 5, 8]);
    let ubot_thresholds = shape.threshold_gene_indices(8);
    assert_eq!(ubot_thresholds.len(), 24);
    assert!(ubot_thresholds.iter().all(|i| (i + 1) % 3 == 0));
}

#[test]
fn network_a_reads_genes_from_its_own_slice() {
    // Actuator 1's thresholds sit at 9 + 2, 9 + 5, 9 + 8 in a corners/[2] genome.
    let corners = [[0, 1, 2, 3], [0, 1, 2, 3]];
    let settings = snn_settings(SnnInput::Corners, false);
    let mut controller = SnnController::new(&corners, 4, settings).unwrap();
    let genome: Vec<f64> = (0..18).map(|i| i as f64).collect();
    controller
        .reset(&genome, &[0.0, 1.0, 0.0, 1.0], &[1.0, 1.0, 0.0, 0.0])
        .unwrap();
    let thresholds: Vec<f64> = controller.networks()[1]
        .neurons()
        .map(|(_, _, neuron)| neuron.threshold())
        .collect();
    assert_eq!(thresholds, vec![11.0, 14.0, 17.0]);
}

#[test]
fn empty_hidden_list_connects_the_output_to_the_inputs() {
    let shape = NetworkShape::new(2, &[]).unwrap();
    let mut network = SpikyNet::new(&shape, 0.0, 0.0, Homeostasis::default());
    network.load(&[1.0, 1.0, 3.0]).unwrap();
    assert_eq!(network.update(&[1.0, 1.0]).unwrap(), 0.0);
    assert_eq!(network.update(&[0.5, 0.5]).unwrap(), 1.0, "2 + 1 >= 3");
    assert!(NetworkShape::new(2, &[2, 0]).is_err());
}

fn always_firing_network(mode: HomeostasisMode) -> SpikyNet {
    let homeostasis = Homeostasis {
        enabled: true,
        mode,
        ..Homeostasis::default()
    };
    let shape = NetworkShape::new(1, &[]).unwrap();
    let mut network = SpikyNet::new(&shape, 0.0, 0.0, homeostasis);
    network.load(&[2.0, 0.5]).unwrap();
    network
}

#[test]
fn homeostasis_weakens_a_neuron_that_fires_too_often_at_the_window_end() {
    let mut network = always_firing_network(HomeostasisMode::Homeostatic);
    for _ in 0..9 {
        network.update(&[1.0]).unwrap();
    }
    assert_eq!(
        network.parameters(),
        vec![2.0, 0.5],
        "no change before update 9"
    );
    network.update(&[1.0]).unwrap();
    let eta = Homeostasis::default().rate;
    assert_eq!(
        network.parameters(),
        vec![2.0 * (1.0 - eta), 0.5 + eta * 0.5]
    );
    assert_eq!(network.output().high_duty_adjustments(), 1);
    assert_eq!(network.output().low_duty_adjustments(), 0);
}

#[test]
fn homeostasis_strengthens_a_silent_neuron() {
    let homeostasis = Homeostasis {
        enabled: true,
        ..Homeostasis::default()
    };
    let eta = homeostasis.rate;
    let shape = NetworkShape::new(1, &[]).unwrap();
    let mut network = SpikyNet::new(&shape, 1.0, 1.0, homeostasis);
    network.load(&[1.0, 5.0]).unwrap();
    for _ in 0..10 {
        network.update(&[1.0]).unwrap();
    }
    assert_eq!(network.parameters(), vec![1.0 + eta, 5.0 - eta * 5.0]);
    assert_eq!(network.output().low_duty_adjustments(), 1);
}

#[test]
fn paper_literal_homeostasis_scales_weights_and_threshold_together() {
    let mut network = always_firing_network(HomeostasisMode::PaperLiteral);
    for _ in 0..10 {
        network.update(&[1.0]).unwrap();
    }
    let eta = Homeostasis::default().rate;
    assert_eq!(
        network.parameters(),
        vec![2.0 * (1.0 + eta), 0.5 * (1.0 + eta)]
    );
}

#[test]
fn homeostasis_changes_do_not_survive_a_reload() {
    let mut network = always_firing_network(HomeostasisMode::Homeostatic);
    for _ in 0..10 {
        network.update(&[1.0]).unwrap();
    }
    assert_ne!(network.parameters(), vec![2.0, 0.5]);
    network.load(&[2.0, 0.5]).unwrap();
    assert_eq!(network.parameters(), vec![2.0, 0.5]);
    assert_eq!(network.output().high_duty_adjustments(), 0);
}

#[test]
fn disabled_homeostasis_leaves_parameters_alone() {
    let shape = NetworkShape::new(1, &[]).unwrap();
    let mut network = SpikyNet::new(&shape, 0.0, 0.0, Homeostasis::default());
    network.load(&[2.0, 0.5]).unwrap();
    for _ in 0..30 {
        network.update(&[1.0]).unwrap();
    }
    assert_eq!(network.parameters(), vec![2.0, 0.5]);
}

#[test]
fn logs_csv_has_the_published_layout() {
    let corners = [[0, 1, 2, 3], [0, 1, 2, 3]];
    let settings = snn_settings(SnnInput::Corners, false);
    let mut controller = SnnController::new(&corners, 4, settings).unwrap();
    controller.keep_logs();
    let xs = [0.0, 1.0, 0.0, 1.0];
    let ys = [1.0, 1.0, 0.0, 0.0];
    controller.reset(&seeded_genome(18, 3), &xs, &ys).unwrap();
    let mut actions = [0.0; 2];
    for step in 0..3 {
        controller.act(step, &xs, &ys, &mut actions).unwrap();
    }
    let mut out = Vec::new();
    controller.write_logs_csv(&mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "SNN,layer,neuron,log,step0,step1,step2");
    // 2 networks × 3 neurons × 3 logs.
    assert_eq!(lines.len(), 1 + 18);
    let keys: Vec<String> = lines[1..]
        .iter()
        .map(|line| line.split(',').take(4).collect::<Vec<_>>().join(","))
        .collect();
    assert_eq!(keys[0], "0,hidden0,0,levellog");
    assert_eq!(keys[1], "0,hidden0,0,firelog");
    assert_eq!(keys[2], "0,hidden0,0,dutycyclelog");
    assert_eq!(keys[3], "0,hidden0,1,levellog");
    assert_eq!(keys[6], "0,output,0,levellog");
    assert_eq!(keys[9], "1,hidden0,0,levellog");
    let neuron = &controller.networks()[0].hidden_layers()[0].neurons()[0];
    let fires: Vec<String> = neuron.fire_log().iter().map(u8::to_string).collect();
    assert_eq!(lines[2].split(',').skip(4).collect::<Vec<_>>(), fires);
}

//! Genome files and the published CSV layout.

use crate::support::control::seeded_genome;
use spikewalk_engine::config::{Config, ConfigError};
use spikewalk_engine::runs::genome_file::{
    read_published_csv, CsvRow, GenomeError, GenomeFile, GENOME_FORMAT_VERSION,
};

/// A fresh scratch directory for one test.
fn scratch_dir(test: &str) -> crate::support::TestDir {
    crate::support::fresh_dir(&format!("control-{test}"))
}

fn published_csv(genes: usize, rows: &[(usize, f64, f64)]) -> (String, Vec<Vec<f64>>) {
    let mut text = String::from("generation,best_fitness,best_so_far");
    for gene in 0..genes {
        text.push_str(&format!(",weight{gene}"));
    }
    text.push('\n');
    let mut genomes = Vec::new();
    for (row, &(generation, best, so_far)) in rows.iter().enumerate() {
        let genome = seeded_genome(genes, row as u64);
        text.push_str(&format!("{generation},{best:?},{so_far:?}"));
        for gene in &genome {
            text.push_str(&format!(",{gene:?}"));
        }
        text.push('\n');
        genomes.push(genome);
    }
    (text, genomes)
}

#[test]
fn genome_file_round_trips_bit_for_bit() {
    let dir = scratch_dir("round-trip");
    let path = dir.join("best.json");
    let config =
        Config::from_json_str(r#"{"preset": "exp-framework", "hidden_sizes": [3]}"#, "t").unwrap();
    let mut file = GenomeFile::new(config, seeded_genome(8 * 13, 5));
    file.fitness = Some(93.41234567890123);
    file.generation = Some(49);
    file.population = Some(3);
    file.seed = Some(42);
    file.write(&path).unwrap();
    let read = GenomeFile::read(&path).unwrap();
    assert_eq!(read, file);
    let bits = |g: &[f64]| g.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&read.genome), bits(&file.genome));
    read.check_length(8).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let stored: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(stored["format_version"], GENOME_FORMAT_VERSION);
    assert_eq!(stored["config"]["hidden_sizes"], serde_json::json!([3]));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn genome_file_refuses_other_format_versions_and_unknown_keys() {
    let file = GenomeFile::new(Config::builtin("paper").unwrap(), vec![0.0; 72]);
    let mut stored: serde_json::Value = serde_json::from_str(&file.to_json_string()).unwrap();
    stored["format_version"] = serde_json::json!(GENOME_FORMAT_VERSION + 1);
    let err = GenomeFile::from_json_str(&stored.to_string(), "g.json".as_ref()).unwrap_err();
    assert!(matches!(err, GenomeError::FormatVersion { .. }), "{err}");
    stored["format_version"] = serde_json::json!(GENOME_FORMAT_VERSION);
    stored["config"]["spike_dekay"] = serde_json::json!(0.1);
    let err = GenomeFile::from_json_str(&stored.to_string(), "g.json".as_ref()).unwrap_err();
    assert!(err.to_string().contains("spike_dekay"), "{err}");
}

#[test]
fn non_finite_fitness_is_stored_as_absent() {
    let mut file = GenomeFile::new(Config::builtin("paper").unwrap(), vec![0.0; 72]);
    file.fitness = Some(f64::INFINITY);
    let read = GenomeFile::from_json_str(&file.to_json_string(), "g.json".as_ref()).unwrap();
    assert_eq!(read.fitness, None);
}

#[test]
fn genome_length_mismatch_names_both_lengths_and_the_settings() {
    let config = Config::builtin("paper").unwrap();
    let err = config.check_genome_length(8, &vec![0.0; 152]).unwrap_err();
    let ConfigError::GenomeLength(mismatch) = &err else {
        panic!("expected a length error, got {err}");
    };
    assert_eq!((mismatch.expected, mismatch.found), (72, 152));
    let message = err.to_string();
    for needed in [
        "72",
        "152",
        "snn_input = corners",
        "hidden_sizes = [2]",
        "8 actuators",
    ] {
        assert!(
            message.contains(needed),
            "`{needed}` missing from: {message}"
        );
    }
    let sine = Config::from_json_str(r#"{"controller": "sine"}"#, "t").unwrap();
    let message = sine
        .check_genome_length(8, &[0.0; 72])
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("24") && message.contains("sine"),
        "{message}"
    );
}

#[test]
fn published_csv_row_is_picked_by_generation() {
    let dir = scratch_dir("csv-generation");
    let path = dir.join("run.csv");
    let (text, genomes) =
        published_csv(72, &[(0, 99.5, 99.5), (1, 97.25, 97.25), (2, 98.0, 97.25)]);
    std::fs::write(&path, text).unwrap();
    let row = read_published_csv(&path, CsvRow::Generation(2)).unwrap();
    assert_eq!(row.generation, 2);
    assert_eq!(row.best_fitness, 98.0);
    assert_eq!(row.best_so_far, 97.25);
    assert_eq!(row.genome, genomes[2]);
    let missing = read_published_csv(&path, CsvRow::Generation(7)).unwrap_err();
    assert!(matches!(missing, GenomeError::NoSuchRow { .. }));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn published_csv_best_row_is_the_lowest_best_fitness_earliest_on_ties() {
    let dir = scratch_dir("csv-best");
    let path = dir.join("run.csv");
    let rows = [
        (0, 99.5, 99.5),
        (1, 96.0, 96.0),
        (2, 97.0, 96.0),
        (3, 96.0, 96.0),
    ];
    let (text, genomes) = published_csv(9, &rows);
    std::fs::write(&path, text).unwrap();
    let best = read_published_csv(&path, CsvRow::Best).unwrap();
    assert_eq!(best.generation, 1);
    assert_eq!(best.genome, genomes[1]);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn published_csv_accepts_a_pandas_index_column_and_float_generations() {
    let dir = scratch_dir("csv-pandas");
    let path = dir.join("run.csv");
    let text = ",generation,best_fitness,best_so_far,weight0,weight1\n\
                0,0.0,99.0,99.0,0.5,-0.25\n\
                1,1.0,98.0,98.0,0.75,1.5\n";
    std::fs::write(&path, text).unwrap();
    let row = read_published_csv(&path, CsvRow::Generation(1)).unwrap();
    assert_eq!(row.genome, vec![0.75, 1.5]);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn published_csv_with_a_broken_layout_is_rejected() {
    let dir = scratch_dir("csv-broken");
    let path = dir.join("run.csv");
    for text in [
        "generation,best_fitness,weight0\n0,1,2\n",
        "generation,best_fitness,best_so_far,weight1\n0,1,1,2\n",
        "generation,best_fitness,best_so_far,weight0,note\n0,1,1,2,x\n",
        "generation,best_fitness,best_so_far,weight0\n0,1,1,abc\n",
    ] {
        std::fs::write(&path, text).unwrap();
        let err = read_published_csv(&path, CsvRow::Best).unwrap_err();
        assert!(
            matches!(err, GenomeError::CsvLayout { .. }),
            "{text}: {err}"
        );
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn genome_from_a_published_csv_fits_the_paper_config() {
    let dir = scratch_dir("csv-fit");
    let path = dir.join("run.csv");
    let (text, _) = published_csv(72, &[(0, 99.0, 99.0)]);
    std::fs::write(&path, text).unwrap();
    let row = read_published_csv(&path, CsvRow::Best).unwrap();
    let mut file = GenomeFile::new(Config::builtin("paper").unwrap(), row.genome);
    file.generation = Some(row.generation);
    file.fitness = Some(row.best_fitness);
    file.check_length(8).unwrap();
    std::fs::remove_dir_all(dir).unwrap();
}

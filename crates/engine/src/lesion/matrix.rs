//! A matrix with named, labelled axes: the shape every lesion measure is reported in.

use serde::ser::SerializeStruct;
use serde::{Serialize, Serializer};

/// A `rows × columns` matrix of one measure, with its axes named and every row and column
/// labelled (`a0`, `a1`, … for actuators). Values are row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct LabelledMatrix {
    /// Short name of the measure; also the CSV file stem (`input_mad`).
    pub name: String,
    /// What the values are, with units.
    pub description: String,
    /// What a row is (`lesioned`, `source`).
    pub row_axis: String,
    /// What a column is (`affected`, `target`).
    pub column_axis: String,
    /// One label per row.
    pub row_labels: Vec<String>,
    /// One label per column.
    pub column_labels: Vec<String>,
    /// `rows × columns` values, row-major.
    pub values: Vec<f64>,
}

impl LabelledMatrix {
    /// A square matrix over `labels` with `value(row, column)` in every cell.
    pub fn square(
        name: &str,
        description: &str,
        (row_axis, column_axis): (&str, &str),
        labels: &[String],
        mut value: impl FnMut(usize, usize) -> f64,
    ) -> Self {
        let n = labels.len();
        let mut values = Vec::with_capacity(n * n);
        for row in 0..n {
            for column in 0..n {
                values.push(value(row, column));
            }
        }
        Self {
            name: name.to_owned(),
            description: description.to_owned(),
            row_axis: row_axis.to_owned(),
            column_axis: column_axis.to_owned(),
            row_labels: labels.to_vec(),
            column_labels: labels.to_vec(),
            values,
        }
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.row_labels.len()
    }

    /// Number of columns.
    pub fn columns(&self) -> usize {
        self.column_labels.len()
    }

    /// The value at (`row`, `column`).
    pub fn get(&self, row: usize, column: usize) -> f64 {
        self.values[row * self.columns() + column]
    }

    /// One row.
    pub fn row(&self, row: usize) -> &[f64] {
        let columns = self.columns();
        &self.values[row * columns..(row + 1) * columns]
    }

    /// The label of the CSV's top-left cell: `row_axis\column_axis`.
    pub fn corner_label(&self) -> String {
        format!("{}\\{}", self.row_axis, self.column_axis)
    }

    /// Mean of each row over its off-diagonal cells (a square matrix's "effect on the
    /// others"); NaN cells are skipped, and a row without finite cells gives NaN.
    pub fn off_diagonal_row_means(&self) -> Vec<f64> {
        (0..self.rows())
            .map(|row| {
                let cells: Vec<f64> = self
                    .row(row)
                    .iter()
                    .enumerate()
                    .filter(|&(column, value)| column != row && !value.is_nan())
                    .map(|(_, &value)| value)
                    .collect();
                if cells.is_empty() {
                    f64::NAN
                } else {
                    cells.iter().sum::<f64>() / cells.len() as f64
                }
            })
            .collect()
    }

    /// The off-diagonal cells ordered by value, largest first (ties: row, then column order);
    /// NaN cells are left out.
    pub fn largest_off_diagonal(&self) -> Vec<(usize, usize, f64)> {
        let mut cells: Vec<(usize, usize, f64)> = (0..self.rows())
            .flat_map(|row| (0..self.columns()).map(move |column| (row, column)))
            .filter(|&(row, column)| row != column)
            .map(|(row, column)| (row, column, self.get(row, column)))
            .filter(|cell| !cell.2.is_nan())
            .collect();
        cells.sort_by(|a, b| b.2.total_cmp(&a.2));
        cells
    }
}

/// As JSON: the axes, labels and the values as nested rows (non-finite values become null).
impl Serialize for LabelledMatrix {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let rows: Vec<&[f64]> = (0..self.rows()).map(|row| self.row(row)).collect();
        let mut state = serializer.serialize_struct("LabelledMatrix", 7)?;
        state.serialize_field("name", &self.name)?;
        state.serialize_field("description", &self.description)?;
        state.serialize_field("row_axis", &self.row_axis)?;
        state.serialize_field("column_axis", &self.column_axis)?;
        state.serialize_field("row_labels", &self.row_labels)?;
        state.serialize_field("column_labels", &self.column_labels)?;
        state.serialize_field("values", &rows)?;
        state.end()
    }
}

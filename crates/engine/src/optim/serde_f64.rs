//! Serde helpers for optimizer state.
//!
//! Checkpoints must round-trip bit for bit through JSON, but JSON has no spelling for
//! ±inf or NaN (serde_json writes `null` and then fails to read it back). Fitness values
//! can legitimately be infinite (NaN fitness is stored as +inf), so every float in the
//! state goes through these helpers: finite values stay plain JSON numbers, the others
//! become the strings `"inf"`, `"-inf"` and `"nan"`. nalgebra's own serde support is
//! not enabled in this crate, so vectors and matrices are written here as well.

use nalgebra::{DMatrix, DVector};
use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// One float as stored in a checkpoint.
#[derive(Serialize, Deserialize)]
#[serde(untagged)]
enum Repr {
    Number(f64),
    Text(String),
}

impl Repr {
    fn from_f64(value: f64) -> Self {
        if value.is_finite() {
            Repr::Number(value)
        } else if value.is_nan() {
            Repr::Text("nan".into())
        } else if value > 0.0 {
            Repr::Text("inf".into())
        } else {
            Repr::Text("-inf".into())
        }
    }

    fn into_f64<E: serde::de::Error>(self) -> Result<f64, E> {
        match self {
            Repr::Number(value) => Ok(value),
            Repr::Text(text) => match text.as_str() {
                "inf" => Ok(f64::INFINITY),
                "-inf" => Ok(f64::NEG_INFINITY),
                "nan" => Ok(f64::NAN),
                other => Err(E::custom(format!(
                    "expected a number, \"inf\", \"-inf\" or \"nan\", found \"{other}\""
                ))),
            },
        }
    }
}

fn to_reprs(values: &[f64]) -> Vec<Repr> {
    values.iter().map(|&v| Repr::from_f64(v)).collect()
}

fn from_reprs<E: serde::de::Error>(reprs: Vec<Repr>) -> Result<Vec<f64>, E> {
    reprs.into_iter().map(Repr::into_f64).collect()
}

/// A single `f64`.
pub mod scalar {
    use super::*;

    pub fn serialize<S: Serializer>(value: &f64, serializer: S) -> Result<S::Ok, S::Error> {
        Repr::from_f64(*value).serialize(serializer)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
        Repr::deserialize(deserializer)?.into_f64()
    }
}

/// An `Option<f64>`.
pub mod option {
    use super::*;

    pub fn serialize<S: Serializer>(value: &Option<f64>, serializer: S) -> Result<S::Ok, S::Error> {
        value.map(Repr::from_f64).serialize(serializer)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Option<f64>, D::Error> {
        Option::<Repr>::deserialize(deserializer)?
            .map(Repr::into_f64)
            .transpose()
    }
}

/// A `Vec<f64>`.
pub mod vec {
    use super::*;

    pub fn serialize<S: Serializer>(values: &[f64], serializer: S) -> Result<S::Ok, S::Error> {
        to_reprs(values).serialize(serializer)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Vec<f64>, D::Error> {
        from_reprs(Vec::<Repr>::deserialize(deserializer)?)
    }
}

/// A `DVector<f64>`, written as a list.
pub mod dvector {
    use super::*;

    pub fn serialize<S: Serializer>(
        values: &DVector<f64>,
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        to_reprs(values.as_slice()).serialize(serializer)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<DVector<f64>, D::Error> {
        Ok(DVector::from_vec(from_reprs(Vec::<Repr>::deserialize(
            deserializer,
        )?)?))
    }
}

#[derive(Serialize, Deserialize)]
struct MatrixRepr {
    rows: usize,
    cols: usize,
    /// Column-major, as nalgebra stores it.
    data: Vec<Repr>,
}

/// A `DMatrix<f64>`, written as its shape and column-major data.
pub mod dmatrix {
    use super::*;

    pub fn serialize<S: Serializer>(
        matrix: &DMatrix<f64>,
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        MatrixRepr {
            rows: matrix.nrows(),
            cols: matrix.ncols(),
            data: to_reprs(matrix.as_slice()),
        }
        .serialize(serializer)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<DMatrix<f64>, D::Error> {
        let repr = MatrixRepr::deserialize(deserializer)?;
        if repr.rows.checked_mul(repr.cols) != Some(repr.data.len()) {
            return Err(D::Error::custom(format!(
                "matrix of {} x {} needs {} values, found {}",
                repr.rows,
                repr.cols,
                repr.rows.saturating_mul(repr.cols),
                repr.data.len()
            )));
        }
        Ok(DMatrix::from_vec(
            repr.rows,
            repr.cols,
            from_reprs(repr.data)?,
        ))
    }
}

//! A within-subject table: every subject observed exactly once in every cell of one or two
//! within-subject factors, checked and laid out for the repeated-measures statistics.

use std::collections::HashMap;

use crate::error::StatsError;

/// A balanced within-subject table: `n` subjects, each observed once in each of the `k`
/// cells of one factor or of two crossed factors.
///
/// Cells are ordered row-major: with factors A (`a` levels) and B (`b` levels), cell
/// `i * b + j` is (A = level i, B = level j). Levels and subjects are in order of first
/// appearance in the input. Values are in the response's units.
#[derive(Debug, Clone, PartialEq)]
pub struct WithinTable {
    /// The factors' names (one or two).
    pub factors: Vec<String>,
    /// Each factor's levels, in order of first appearance.
    pub levels: Vec<Vec<String>>,
    /// The subjects, in order of first appearance.
    pub subjects: Vec<String>,
    /// The observations, `values[s * cells + c]` for subject `s` and cell `c`.
    pub values: Vec<f64>,
}

impl WithinTable {
    /// Builds the table of response `y` observed on `subject` at the levels of `factors`
    /// (each a name and one label per observation; one or two factors).
    ///
    /// # Errors
    ///
    /// An empty response; a subject or factor column of another length than `y`; a NaN or
    /// infinite observation; no factor or more than two; a factor with fewer than two
    /// levels; a single subject; a subject that lacks a cell (the error names the first such
    /// subject, its missing cells and how many other subjects lack some) or is observed
    /// twice in one.
    pub fn new(
        y: &[f64],
        subject: &[&str],
        factors: &[(&str, &[&str])],
    ) -> Result<WithinTable, StatsError> {
        if y.is_empty() {
            return Err(StatsError::Empty {
                what: "the response",
            });
        }
        if subject.len() != y.len() {
            return Err(StatsError::FactorLengthMismatch {
                factor: "the subject column".to_owned(),
                labels: subject.len(),
                observations: y.len(),
            });
        }
        if factors.is_empty() || factors.len() > 2 {
            return Err(StatsError::WithinFactorCount {
                factors: factors.len(),
            });
        }
        for (name, labels) in factors {
            if labels.len() != y.len() {
                return Err(StatsError::FactorLengthMismatch {
                    factor: (*name).to_owned(),
                    labels: labels.len(),
                    observations: y.len(),
                });
            }
        }
        if let Some((index, &value)) = y.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(StatsError::NonFiniteObservation { index, value });
        }
        let mut levels = Vec::new();
        let mut level_index = Vec::new();
        for (name, labels) in factors {
            let (order, idx) = first_seen(labels);
            if order.len() < 2 {
                return Err(StatsError::TooFewLevels {
                    factor: (*name).to_owned(),
                    levels: order.iter().map(|s| s.to_string()).collect(),
                });
            }
            levels.push(order);
            level_index.push(idx);
        }
        let (subjects, subject_index) = first_seen(subject);
        if subjects.len() < 2 {
            return Err(StatsError::SingleSubject {
                subject: subjects[0].to_owned(),
            });
        }
        let sizes: Vec<usize> = levels.iter().map(Vec::len).collect();
        let cells: usize = sizes.iter().product();
        let cell_of = |k: usize| -> usize {
            level_index
                .iter()
                .zip(&sizes)
                .fold(0, |c, (idx, &size)| c * size + idx[k])
        };
        let n = subjects.len();
        let mut count = vec![0usize; n * cells];
        let mut values = vec![f64::NAN; n * cells];
        for (k, &v) in y.iter().enumerate() {
            let slot = subject_index[k] * cells + cell_of(k);
            count[slot] += 1;
            values[slot] = v;
        }
        let cell_name = |c: usize| -> String {
            let mut rest = c;
            let mut parts = Vec::new();
            for f in (0..factors.len()).rev() {
                parts.push(format!("{} = {}", factors[f].0, levels[f][rest % sizes[f]]));
                rest /= sizes[f];
            }
            parts.reverse();
            parts.join(", ")
        };
        if let Some(slot) = count.iter().position(|&c| c > 1) {
            return Err(StatsError::DuplicateCell {
                subject: subjects[slot / cells].to_owned(),
                cell: cell_name(slot % cells),
                count: count[slot],
            });
        }
        let lacking: Vec<usize> = (0..n)
            .filter(|s| count[s * cells..(s + 1) * cells].contains(&0))
            .collect();
        if let Some(&s) = lacking.first() {
            let missing: Vec<String> = (0..cells)
                .filter(|c| count[s * cells + c] == 0)
                .map(|c| format!("({})", cell_name(c)))
                .collect();
            return Err(StatsError::MissingCell {
                subject: subjects[s].to_owned(),
                cells: missing,
                others: lacking.len() - 1,
            });
        }
        Ok(WithinTable {
            factors: factors.iter().map(|(n, _)| (*n).to_owned()).collect(),
            levels: levels
                .into_iter()
                .map(|l| l.into_iter().map(str::to_owned).collect())
                .collect(),
            subjects: subjects.into_iter().map(str::to_owned).collect(),
            values,
        })
    }

    /// Number of subjects.
    pub fn n_subjects(&self) -> usize {
        self.subjects.len()
    }

    /// Number of cells (the product of the factors' level counts).
    pub fn n_cells(&self) -> usize {
        self.levels.iter().map(Vec::len).product()
    }

    /// Subject `s`'s observations, one per cell (row-major), in the response's units.
    pub fn subject_row(&self, s: usize) -> &[f64] {
        let k = self.n_cells();
        &self.values[s * k..(s + 1) * k]
    }

    /// The cell means over the subjects, row-major, in the response's units.
    pub fn cell_means(&self) -> Vec<f64> {
        let k = self.n_cells();
        (0..k)
            .map(|c| {
                let column: Vec<f64> = (0..self.n_subjects())
                    .map(|s| self.values[s * k + c])
                    .collect();
                mean(&column)
            })
            .collect()
    }
}

/// Distinct labels in order of first appearance, and each label's index.
fn first_seen<'a>(labels: &[&'a str]) -> (Vec<&'a str>, Vec<usize>) {
    let mut order: Vec<&str> = Vec::new();
    let mut index: HashMap<&str, usize> = HashMap::new();
    let idx = labels
        .iter()
        .map(|&label| {
            *index.entry(label).or_insert_with(|| {
                order.push(label);
                order.len() - 1
            })
        })
        .collect();
    (order, idx)
}

/// Mean with one correction pass.
pub(crate) fn mean(values: &[f64]) -> f64 {
    let n = values.len() as f64;
    let m = values.iter().sum::<f64>() / n;
    m + values.iter().map(|v| v - m).sum::<f64>() / n
}

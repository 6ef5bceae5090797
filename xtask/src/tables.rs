//! Tidy tables written as Parquet through polars (the only crate that needs polars).

use std::path::Path;

use polars::prelude::*;

/// A table under construction from a slice of rows: each column is a function of a row.
pub struct Table<'a, R> {
    rows: &'a [R],
    columns: Vec<Column>,
}

impl<'a, R> Table<'a, R> {
    /// A table with one row per element of `rows` and no columns yet.
    pub fn of(rows: &'a [R]) -> Table<'a, R> {
        Table {
            rows,
            columns: Vec::new(),
        }
    }

    /// Adds a column of floats.
    pub fn f64(mut self, name: &str, value: impl Fn(&R) -> f64) -> Self {
        let values: Vec<f64> = self.rows.iter().map(value).collect();
        self.columns.push(Column::new(name.into(), values));
        self
    }

    /// Adds a column of strings.
    pub fn str(mut self, name: &str, value: impl Fn(&R) -> String) -> Self {
        let values: Vec<String> = self.rows.iter().map(value).collect();
        self.columns.push(Column::new(name.into(), values));
        self
    }

    /// Adds a column of unsigned integers.
    pub fn u64(mut self, name: &str, value: impl Fn(&R) -> u64) -> Self {
        let values: Vec<u64> = self.rows.iter().map(value).collect();
        self.columns.push(Column::new(name.into(), values));
        self
    }

    /// Writes the table to `path` as Parquet, through a temporary file and a rename.
    pub fn write_parquet(self, path: &Path) -> Result<(), Box<dyn std::error::Error>> {
        let mut df = DataFrame::new_infer_height(self.columns)?;
        let tmp = extensor_model::error::temporary_for(path, "")
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let result = (|| -> Result<(), Box<dyn std::error::Error>> {
            let file = std::fs::File::create(&tmp)?;
            ParquetWriter::new(file).finish(&mut df)?;
            std::fs::rename(&tmp, path)?;
            Ok(())
        })();
        if result.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        result.map_err(|e| format!("{}: {e}", path.display()).into())
    }
}

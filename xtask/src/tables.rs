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

    /// Adds a column of floats that may be missing (null in the table).
    pub fn opt_f64(mut self, name: &str, value: impl Fn(&R) -> Option<f64>) -> Self {
        let values: Vec<Option<f64>> = self.rows.iter().map(value).collect();
        self.columns.push(Column::new(name.into(), values));
        self
    }

    /// Adds a column of booleans.
    pub fn bool(mut self, name: &str, value: impl Fn(&R) -> bool) -> Self {
        let values: Vec<bool> = self.rows.iter().map(value).collect();
        self.columns.push(Column::new(name.into(), values));
        self
    }

    /// Adds a column of booleans that may be missing (null in the table).
    pub fn opt_bool(mut self, name: &str, value: impl Fn(&R) -> Option<bool>) -> Self {
        let values: Vec<Option<bool>> = self.rows.iter().map(value).collect();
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

    /// The table as a frame.
    pub fn frame(self) -> Result<DataFrame, Box<dyn std::error::Error>> {
        Ok(DataFrame::new_infer_height(self.columns)?)
    }

    /// Writes the table to `path` as Parquet, through a temporary file and a rename.
    pub fn write_parquet(self, path: &Path) -> Result<(), Box<dyn std::error::Error>> {
        let mut df = self.frame()?;
        write_frame(&mut df, path)
    }
}

/// A Parquet table read back, with column accessors whose errors name the file and column.
pub struct ReadTable {
    path: String,
    df: DataFrame,
}

impl ReadTable {
    /// Reads `path`.
    pub fn read(path: &Path) -> Result<ReadTable, Box<dyn std::error::Error>> {
        let name = path.display().to_string();
        let file = std::fs::File::open(path).map_err(|e| format!("{name}: {e}"))?;
        let df = ParquetReader::new(file)
            .finish()
            .map_err(|e| format!("{name}: not a readable Parquet file: {e}"))?;
        Ok(ReadTable { path: name, df })
    }

    /// Number of rows.
    pub fn height(&self) -> usize {
        self.df.height()
    }

    /// The column names.
    pub fn names(&self) -> Vec<String> {
        self.df
            .get_column_names()
            .iter()
            .map(|n| n.to_string())
            .collect()
    }

    fn column(&self, name: &str) -> Result<&Column, Box<dyn std::error::Error>> {
        self.df.column(name).map_err(|_| {
            format!(
                "{}: no column {name:?} (it has {})",
                self.path,
                self.names().join(", ")
            )
            .into()
        })
    }

    /// A numeric column as floats; errors on a non-numeric column or a missing value.
    pub fn f64s(&self, name: &str) -> Result<Vec<f64>, Box<dyn std::error::Error>> {
        let c = self.column(name)?;
        if !c.dtype().is_primitive_numeric() {
            return Err(format!(
                "{}: column {name:?} is {}, not numeric",
                self.path,
                c.dtype()
            )
            .into());
        }
        let c = c.cast(&DataType::Float64)?;
        let values: Vec<Option<f64>> = c.f64()?.iter().collect();
        values
            .into_iter()
            .enumerate()
            .map(|(i, v)| {
                v.ok_or_else(|| {
                    format!("{}: column {name:?}, row {i}: missing value", self.path).into()
                })
            })
            .collect()
    }

    /// A boolean column, a missing value `None`.
    pub fn opt_bools(&self, name: &str) -> Result<Vec<Option<bool>>, Box<dyn std::error::Error>> {
        let c = self.column(name)?;
        let b = c.bool().map_err(|_| {
            format!(
                "{}: column {name:?} is {}, not boolean",
                self.path,
                c.dtype()
            )
        })?;
        Ok(b.iter().collect())
    }

    /// Any column as text (numbers formatted as polars does); errors on a missing value.
    pub fn strings(&self, name: &str) -> Result<Vec<String>, Box<dyn std::error::Error>> {
        let c = self.column(name)?.cast(&DataType::String)?;
        let values: Vec<Option<&str>> = c.str()?.iter().collect();
        values
            .into_iter()
            .enumerate()
            .map(|(i, v)| {
                v.map(str::to_string).ok_or_else(|| {
                    format!("{}: column {name:?}, row {i}: missing value", self.path).into()
                })
            })
            .collect()
    }
}

/// Writes a frame to `path` as Parquet, through a temporary file and a rename.
pub fn write_frame(df: &mut DataFrame, path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let tmp = extensor_model::files::temporary_for(path, "")
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let result = (|| -> Result<(), Box<dyn std::error::Error>> {
        let file = std::fs::File::create(&tmp)?;
        ParquetWriter::new(file).finish(df)?;
        std::fs::rename(&tmp, path)?;
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|e| format!("{}: {e}", path.display()).into())
}

/// A Monte Carlo run's bundle means (`bundle_means.parquet`) as rows.
pub fn read_bundle_means(
    path: &Path,
) -> Result<Vec<extensor_montecarlo::BundleMean>, Box<dyn std::error::Error>> {
    let t = ReadTable::read(path)?;
    let set_id = t.f64s("set_id")?;
    let posture = t.strings("posture")?;
    let load_n = t.f64s("load_n")?;
    let bundle = t.strings("bundle")?;
    let force = t.f64s("mean_force_n")?;
    Ok((0..t.height())
        .map(|i| extensor_montecarlo::BundleMean {
            set_id: set_id[i] as usize,
            posture: posture[i].clone(),
            load_n: load_n[i],
            bundle: bundle[i].clone(),
            mean_force_n: force[i],
        })
        .collect())
}

/// A Monte Carlo run's fibre forces (`fiber_forces.parquet`) as rows.
pub fn read_fiber_forces(
    path: &Path,
) -> Result<Vec<extensor_montecarlo::FiberForce>, Box<dyn std::error::Error>> {
    let t = ReadTable::read(path)?;
    let set_id = t.f64s("set_id")?;
    let posture = t.strings("posture")?;
    let load_n = t.f64s("load_n")?;
    let structure = t.strings("structure")?;
    let fiber = t.f64s("fiber")?;
    let force = t.f64s("force_n")?;
    Ok((0..t.height())
        .map(|i| extensor_montecarlo::FiberForce {
            set_id: set_id[i] as usize,
            posture: posture[i].clone(),
            load_n: load_n[i],
            structure: structure[i].clone(),
            fiber: fiber[i] as u32,
            force_n: force[i],
        })
        .collect())
}

/// Writes the fibres' percentiles (`fiber_percentiles.parquet`).
pub fn write_fiber_percentiles(
    rows: &[extensor_study::stats::FiberPercentiles],
    path: &Path,
) -> Result<(), Box<dyn std::error::Error>> {
    Table::of(rows)
        .str("posture", |r| r.posture.clone())
        .f64("load_n", |r| r.load_n)
        .str("structure", |r| r.structure.clone())
        .u64("fiber", |r| u64::from(r.fiber))
        .f64("p05_n", |r| r.p05_n)
        .f64("median_n", |r| r.median_n)
        .f64("p95_n", |r| r.p95_n)
        .write_parquet(path)
}

/// Writes the bundles' percentiles (`bundle_percentiles.parquet`).
pub fn write_bundle_percentiles(
    rows: &[extensor_study::stats::BundlePercentiles],
    path: &Path,
) -> Result<(), Box<dyn std::error::Error>> {
    Table::of(rows)
        .str("posture", |r| r.posture.clone())
        .f64("load_n", |r| r.load_n)
        .str("bundle", |r| r.bundle.clone())
        .f64("p05_n", |r| r.p05_n)
        .f64("median_n", |r| r.median_n)
        .f64("p95_n", |r| r.p95_n)
        .write_parquet(path)
}

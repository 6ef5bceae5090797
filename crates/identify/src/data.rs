//! Measured strains: the CSV format (data/strains/README.md) and its reader.
//!
//! One row per measurement:
//!
//! ```text
//! # source: where the numbers come from        <- comment lines: provenance
//! # synthetic: true                            <- `key: value` comments are metadata
//! condition,mcp_deg,pip_deg,dip_deg,EDC_n,UI_n,RI_n,LU_n,structure,strain,sd,n_specimens
//! ext_all_2.9,10,10,10,2.9,2.9,2.9,2.9,extensor_medial_band,0.0123,0.002,7
//! ```
//!
//! Required columns: `condition` (an id; rows of one condition share its posture and
//! forces), `mcp_deg`, `pip_deg`, `dip_deg` (flexion, degrees), `structure` (a structure
//! of the model) and `strain` (dimensionless, in (-1, 1)). Optional: `abd_deg` (MCP
//! ab/adduction, degrees, default 0), one `MUSCLE_n` column per muscle of the model (its
//! force in N; a missing column or an empty cell is 0 N), `sd` (the strain's standard
//! deviation, > 0) and `n_specimens` (a positive integer). Any other column is an error, so
//! that a misspelt muscle is not silently read as 0 N.

use std::collections::{BTreeMap, HashMap};

use extensor_model::network::Loads;
use extensor_model::skeleton::Posture;

use crate::error::IdentifyError;

/// One loading condition: a posture and the muscle forces.
#[derive(Debug, Clone, PartialEq)]
pub struct Condition {
    /// Its id in the file.
    pub id: String,
    /// The posture (deg).
    pub posture: Posture,
    /// Muscle forces (N), every muscle of the model (0 N where the file gives none).
    pub loads: Loads,
}

/// One measurement.
#[derive(Debug, Clone, PartialEq)]
pub struct StrainRow {
    /// Line of the file it was read from (1-based).
    pub line: u64,
    /// Index into [`StrainData::conditions`].
    pub condition: usize,
    /// The structure measured.
    pub structure: String,
    /// Measured strain (dimensionless).
    pub strain: f64,
    /// Its standard deviation, where given.
    pub sd: Option<f64>,
    /// Number of specimens, where given.
    pub specimens: Option<u32>,
}

/// A strain data file, read and checked.
#[derive(Debug, Clone, PartialEq)]
pub struct StrainData {
    /// The file's name, for messages and provenance.
    pub file: String,
    /// The comment lines (without the `#`), in order.
    pub comments: Vec<String>,
    /// `key: value` comment lines.
    pub metadata: BTreeMap<String, String>,
    /// The loading conditions, in order of first appearance.
    pub conditions: Vec<Condition>,
    /// The measurements, in file order.
    pub rows: Vec<StrainRow>,
}

/// A CSV cell as written: quoted (quotes doubled) where the reader would otherwise split it,
/// trim it or, for the first cell of a line, take the line for a comment.
fn quoted(cell: &str, first: bool) -> String {
    let needs = cell.contains([',', '"', '\n', '\r'])
        || cell.trim() != cell
        || (first && cell.starts_with('#'));
    if needs {
        format!("\"{}\"", cell.replace('"', "\"\""))
    } else {
        cell.to_string()
    }
}

const REQUIRED: [&str; 6] = [
    "condition",
    "mcp_deg",
    "pip_deg",
    "dip_deg",
    "structure",
    "strain",
];

/// The smallest standard deviation of strain accepted: far below any measurement's, and
/// its inverse, the residual's weight, stays finite.
pub const MIN_SD: f64 = 1e-9;

/// Most rows a strain file may have.
pub const MAX_ROWS: usize = 1_000_000;

/// The comment lines of `text` (without the `#`, trimmed) and those of them that read
/// `key: value` (keys lower-cased).
fn comments_of(text: &str) -> (Vec<String>, BTreeMap<String, String>) {
    let mut comments = Vec::new();
    let mut metadata = BTreeMap::new();
    for line in text.lines() {
        if let Some(c) = line.trim_start().strip_prefix('#') {
            let c = c.trim().to_string();
            if let Some((k, v)) = c.split_once(':') {
                metadata.insert(k.trim().to_lowercase(), v.trim().to_string());
            }
            comments.push(c);
        }
    }
    (comments, metadata)
}

/// `text` with its whitespace-only lines emptied: the CSV reader skips empty lines and keeps
/// counting lines, but would read a line of spaces as a row.
fn blanked(text: &str) -> String {
    text.split_inclusive('\n')
        .map(|l| {
            if l.trim().is_empty() {
                if l.ends_with('\n') { "\n" } else { "" }
            } else {
                l
            }
        })
        .collect()
}

/// The line numbers of a text's records. csv's positions are where the reader started
/// scanning, which may be a comment or blank line it then skipped: the line a record is on
/// is the first one from there that holds data.
struct Lines<'a>(Vec<&'a str>);

impl Lines<'_> {
    /// The first line from `from` (1-based) that holds data.
    fn data_line(&self, from: u64) -> u64 {
        let mut l = from.max(1);
        while let Some(t) = self.0.get(l as usize - 1) {
            if t.trim().is_empty() || t.starts_with('#') {
                l += 1;
            } else {
                return l;
            }
        }
        from
    }
}

/// One row's cells, checked and converted.
struct Measurement {
    id: String,
    posture: Posture,
    loads: Loads,
    structure: String,
    strain: f64,
    sd: Option<f64>,
    specimens: Option<u32>,
}

/// What a strain file is checked against, and how its errors are named.
struct Reader<'a> {
    file: &'a str,
    structures: &'a [&'a str],
    muscles: &'a [&'a str],
}

impl Reader<'_> {
    fn err(&self, line: u64, column: Option<&str>, msg: String) -> IdentifyError {
        IdentifyError::data(self.file, line, column, msg)
    }

    /// Each column's index, every header checked: known, once, the required ones present.
    fn columns<'h>(
        &self,
        headers: &'h csv::StringRecord,
        line: u64,
    ) -> Result<HashMap<&'h str, usize>, IdentifyError> {
        let muscles = self.muscles;
        let mut index: HashMap<&str, usize> = HashMap::new();
        for (i, h) in headers.iter().enumerate() {
            let known = REQUIRED.contains(&h)
                || ["abd_deg", "sd", "n_specimens"].contains(&h)
                || h.strip_suffix("_n").is_some_and(|m| muscles.contains(&m));
            if !known {
                return Err(self.err(
                    line,
                    Some(h),
                    format!(
                        "unknown column (columns are {}, abd_deg, sd, n_specimens and one MUSCLE_n per muscle of the model: {})",
                        REQUIRED.join(", "),
                        muscles
                            .iter()
                            .map(|m| format!("{m}_n"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ));
            }
            if index.insert(h, i).is_some() {
                return Err(self.err(line, Some(h), "column appears twice".into()));
            }
        }
        for r in REQUIRED {
            if !index.contains_key(r) {
                return Err(self.err(line, Some(r), "required column is missing".into()));
            }
        }
        Ok(index)
    }

    /// The row `record` on line `line`, every cell checked.
    fn measurement(
        &self,
        record: &csv::StringRecord,
        index: &HashMap<&str, usize>,
        line: u64,
    ) -> Result<Measurement, IdentifyError> {
        let err = |column: Option<&str>, msg: String| self.err(line, column, msg);
        let cell = |c: &str| index.get(c).map(|&i| &record[i]);
        let number = |c: &str, blank: Option<f64>| -> Result<Option<f64>, IdentifyError> {
            let Some(text) = cell(c) else {
                return Ok(blank);
            };
            if text.is_empty() {
                return match blank {
                    Some(_) => Ok(blank),
                    None if REQUIRED.contains(&c) => Err(err(Some(c), "is empty".into())),
                    None => Ok(None),
                };
            }
            let v: f64 = text
                .parse()
                .map_err(|_| err(Some(c), format!("{text:?} is not a number")))?;
            if !v.is_finite() {
                return Err(err(Some(c), format!("{text:?} is not a finite number")));
            }
            Ok(Some(v))
        };
        let id = cell("condition").expect("required").to_string();
        if id.is_empty() {
            return Err(err(Some("condition"), "is empty".into()));
        }
        let required = |c: &str| number(c, None).map(|v| v.expect("required"));
        let posture = Posture {
            mcp: required("mcp_deg")?,
            pip: required("pip_deg")?,
            dip: required("dip_deg")?,
            abd: number("abd_deg", Some(0.0))?.unwrap_or(0.0),
        };
        posture
            .check()
            .map_err(|m| err(None, format!("the posture cannot be taken: {m}")))?;
        let mut loads = Loads::new();
        for m in self.muscles {
            let col = format!("{m}_n");
            let f = number(&col, Some(0.0))?.unwrap_or(0.0);
            if f < 0.0 {
                return Err(err(Some(&col), format!("force {f} N is negative")));
            }
            if f > extensor_model::scene::MAX_FORCE {
                return Err(err(
                    Some(&col),
                    format!("force {f} N is beyond any muscle's"),
                ));
            }
            loads.insert(m.to_string(), f);
        }
        let structure = cell("structure").expect("required").to_string();
        if !self.structures.contains(&structure.as_str()) {
            return Err(err(
                Some("structure"),
                format!(
                    "{structure:?} is not a structure of the model (it has {})",
                    self.structures.join(", ")
                ),
            ));
        }
        let strain = required("strain")?;
        if !(strain > -1.0 && strain < 1.0) {
            return Err(err(Some("strain"), format!("{strain} is outside (-1, 1)")));
        }
        let sd = number("sd", None)?;
        if let Some(s) = sd
            && s < MIN_SD
        {
            return Err(err(
                Some("sd"),
                format!(
                    "{s} must be at least {MIN_SD} (a standard deviation of strain; its inverse weights the residual)"
                ),
            ));
        }
        let specimens = match number("n_specimens", None)? {
            None => None,
            Some(v) if v >= 1.0 && v.fract() == 0.0 && v <= u32::MAX as f64 => Some(v as u32),
            Some(v) => {
                return Err(err(
                    Some("n_specimens"),
                    format!("{v} is not a positive integer"),
                ));
            }
        };
        Ok(Measurement {
            id,
            posture,
            loads,
            structure,
            strain,
            sd,
            specimens,
        })
    }
}

/// The conditions and rows read so far: a condition's rows must share its posture and
/// forces, and a structure is measured once per condition.
#[derive(Default)]
struct Table {
    conditions: Vec<Condition>,
    condition_line: Vec<u64>,
    condition_index: HashMap<String, usize>,
    seen: HashMap<(usize, String), u64>,
    rows: Vec<StrainRow>,
}

impl Table {
    /// Adds measurement `m` of line `line`.
    fn add(&mut self, reader: &Reader, m: Measurement, line: u64) -> Result<(), IdentifyError> {
        let id = m.id;
        let c = match self.condition_index.get(&id) {
            Some(&c) => {
                let prev = &self.conditions[c];
                if prev.posture != m.posture || prev.loads != m.loads {
                    return Err(reader.err(
                        line,
                        None,
                        format!(
                            "condition {id:?} has another posture or other forces than on line {}",
                            self.condition_line[c]
                        ),
                    ));
                }
                c
            }
            None => {
                self.condition_index
                    .insert(id.clone(), self.conditions.len());
                self.condition_line.push(line);
                self.conditions.push(Condition {
                    id: id.clone(),
                    posture: m.posture,
                    loads: m.loads,
                });
                self.conditions.len() - 1
            }
        };
        if let Some(prev) = self.seen.insert((c, m.structure.clone()), line) {
            return Err(reader.err(
                line,
                Some("structure"),
                format!(
                    "{} of condition {id:?} is measured twice (also on line {prev})",
                    m.structure
                ),
            ));
        }
        self.rows.push(StrainRow {
            line,
            condition: c,
            structure: m.structure,
            strain: m.strain,
            sd: m.sd,
            specimens: m.specimens,
        });
        Ok(())
    }
}

impl StrainData {
    /// Parses `text` (the contents of `file`), checking structures against `structures` and
    /// force columns against `muscles` (those of the model to be fitted).
    pub fn parse(
        text: &str,
        file: &str,
        structures: &[&str],
        muscles: &[&str],
    ) -> Result<StrainData, IdentifyError> {
        let reader = Reader {
            file,
            structures,
            muscles,
        };
        // A spreadsheet may save the file with a byte-order mark, which would hide a first
        // `# key: value` line from the metadata, and with CRLF line endings.
        let text = extensor_model::files::text_lf(text);
        let (comments, metadata) = comments_of(&text);
        let cleaned = blanked(&text);
        let lines = Lines(cleaned.split('\n').collect());
        let mut csv = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .flexible(false)
            .from_reader(cleaned.as_bytes());
        let headers = csv
            .headers()
            .map_err(|e| {
                reader.err(
                    e.position().map_or(1, |p| p.line()),
                    None,
                    format!("cannot read the header: {e}"),
                )
            })?
            .clone();
        if headers.is_empty() || headers.iter().all(str::is_empty) {
            return Err(reader.err(0, None, "empty file: no header line".into()));
        }
        let header_line = lines.data_line(headers.position().map_or(1, |p| p.line()));
        let index = reader.columns(&headers, header_line)?;
        let mut table = Table::default();
        for record in csv.records() {
            let record = record.map_err(|e| {
                reader.err(
                    lines.data_line(e.position().map_or(0, |p| p.line())),
                    None,
                    format!("malformed row: {e}"),
                )
            })?;
            let line = lines.data_line(record.position().map_or(0, |p| p.line()));
            if table.rows.len() >= MAX_ROWS {
                return Err(reader.err(line, None, format!("more than {MAX_ROWS} rows")));
            }
            let m = reader.measurement(&record, &index, line)?;
            table.add(&reader, m, line)?;
        }
        if table.rows.is_empty() {
            return Err(reader.err(
                0,
                None,
                "no measurements (the file has a header but no rows)".into(),
            ));
        }
        Ok(StrainData {
            file: file.to_string(),
            comments,
            metadata,
            conditions: table.conditions,
            rows: table.rows,
        })
    }

    /// Whether the file says it is synthetic (a `# synthetic: true` comment line).
    pub fn is_synthetic(&self) -> bool {
        self.metadata
            .get("synthetic")
            .is_some_and(|v| matches!(v.to_lowercase().as_str(), "true" | "yes" | "1"))
    }

    /// The structures measured, in order of first appearance.
    pub fn structures(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for r in &self.rows {
            if !out.contains(&r.structure) {
                out.push(r.structure.clone());
            }
        }
        out
    }

    /// The data as CSV text in this format, comments first; `muscles` are the force columns
    /// written (in that order). Cells are quoted where CSV needs it (a comma, a quote, a line
    /// break, a leading `#`), so that [`StrainData::parse`] reads back what was written.
    pub fn to_csv(&self, muscles: &[&str]) -> String {
        let mut out = String::new();
        for c in &self.comments {
            for line in c.split('\n') {
                out.push('#');
                if !line.is_empty() {
                    out.push(' ');
                    out.push_str(line);
                }
                out.push('\n');
            }
        }
        let with_sd = self.rows.iter().any(|r| r.sd.is_some());
        let with_n = self.rows.iter().any(|r| r.specimens.is_some());
        let with_abd = self.conditions.iter().any(|c| c.posture.abd != 0.0);
        let mut header = vec![
            "condition".to_string(),
            "mcp_deg".into(),
            "pip_deg".into(),
            "dip_deg".into(),
        ];
        if with_abd {
            header.push("abd_deg".into());
        }
        header.extend(muscles.iter().map(|m| format!("{m}_n")));
        header.extend(["structure".to_string(), "strain".into()]);
        if with_sd {
            header.push("sd".into());
        }
        if with_n {
            header.push("n_specimens".into());
        }
        let mut out_rows = vec![header];
        for r in &self.rows {
            let c = &self.conditions[r.condition];
            let mut cells = vec![
                c.id.clone(),
                format!("{}", c.posture.mcp),
                format!("{}", c.posture.pip),
                format!("{}", c.posture.dip),
            ];
            if with_abd {
                cells.push(format!("{}", c.posture.abd));
            }
            cells.extend(
                muscles
                    .iter()
                    .map(|m| format!("{}", c.loads.get(*m).copied().unwrap_or(0.0))),
            );
            cells.push(r.structure.clone());
            cells.push(format!("{:e}", r.strain));
            if with_sd {
                cells.push(r.sd.map(|s| format!("{s:e}")).unwrap_or_default());
            }
            if with_n {
                cells.push(r.specimens.map(|n| n.to_string()).unwrap_or_default());
            }
            out_rows.push(cells);
        }
        for cells in out_rows {
            let line: Vec<String> = cells
                .iter()
                .enumerate()
                .map(|(k, c)| quoted(c, k == 0))
                .collect();
            out.push_str(&line.join(","));
            out.push('\n');
        }
        out
    }
}

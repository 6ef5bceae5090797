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

impl StrainData {
    /// Parses `text` (the contents of `file`), checking structures against `structures` and
    /// force columns against `muscles` (those of the model to be fitted).
    pub fn parse(
        text: &str,
        file: &str,
        structures: &[&str],
        muscles: &[&str],
    ) -> Result<StrainData, IdentifyError> {
        let err = |line: u64, column: Option<&str>, msg: String| {
            IdentifyError::data(file, line, column, msg)
        };
        // A spreadsheet may save the file with a byte-order mark, which would hide a first
        // `# key: value` line from the metadata, and with CRLF line endings.
        let text = extensor_model::files::text_lf(text);
        let text = text.as_ref();
        let mut comments = Vec::new();
        let mut metadata = BTreeMap::new();
        for line in text.lines() {
            let t = line.trim_start();
            if let Some(c) = t.strip_prefix('#') {
                let c = c.trim().to_string();
                if let Some((k, v)) = c.split_once(':') {
                    metadata.insert(k.trim().to_lowercase(), v.trim().to_string());
                }
                comments.push(c);
            }
        }
        // Whitespace-only lines are blank lines (the reader skips empty ones and keeps
        // counting lines).
        let cleaned: String = text
            .split_inclusive('\n')
            .map(|l| {
                if l.trim().is_empty() {
                    if l.ends_with('\n') { "\n" } else { "" }
                } else {
                    l
                }
            })
            .collect();
        let mut reader = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .flexible(false)
            .from_reader(cleaned.as_bytes());
        let headers = reader
            .headers()
            .map_err(|e| {
                err(
                    e.position().map_or(1, |p| p.line()),
                    None,
                    format!("cannot read the header: {e}"),
                )
            })?
            .clone();
        if headers.is_empty() || headers.iter().all(str::is_empty) {
            return Err(err(0, None, "empty file: no header line".into()));
        }
        // csv's positions are where the reader started scanning, which may be a comment or
        // blank line it then skipped: the line a record is on is the first one from there
        // that holds data.
        let lines: Vec<&str> = cleaned.split('\n').collect();
        let data_line = |from: u64| -> u64 {
            let mut l = from.max(1);
            while let Some(t) = lines.get(l as usize - 1) {
                if t.trim().is_empty() || t.starts_with('#') {
                    l += 1;
                } else {
                    return l;
                }
            }
            from
        };
        let header_line = data_line(headers.position().map_or(1, |p| p.line()));
        let mut index: HashMap<&str, usize> = HashMap::new();
        for (i, h) in headers.iter().enumerate() {
            let known = REQUIRED.contains(&h)
                || ["abd_deg", "sd", "n_specimens"].contains(&h)
                || h.strip_suffix("_n").is_some_and(|m| muscles.contains(&m));
            if !known {
                return Err(err(
                    header_line,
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
                return Err(err(header_line, Some(h), "column appears twice".into()));
            }
        }
        for r in REQUIRED {
            if !index.contains_key(r) {
                return Err(err(
                    header_line,
                    Some(r),
                    "required column is missing".into(),
                ));
            }
        }
        let mut conditions: Vec<Condition> = Vec::new();
        let mut condition_line: Vec<u64> = Vec::new();
        let mut condition_index: HashMap<String, usize> = HashMap::new();
        let mut seen: HashMap<(usize, String), u64> = HashMap::new();
        let mut rows = Vec::new();
        for record in reader.records() {
            let record = record.map_err(|e| {
                err(
                    data_line(e.position().map_or(0, |p| p.line())),
                    None,
                    format!("malformed row: {e}"),
                )
            })?;
            let line = data_line(record.position().map_or(0, |p| p.line()));
            if rows.len() >= MAX_ROWS {
                return Err(err(line, None, format!("more than {MAX_ROWS} rows")));
            }
            let cell = |c: &str| index.get(c).map(|&i| &record[i]);
            let number = |c: &str, blank: Option<f64>| -> Result<Option<f64>, IdentifyError> {
                let Some(text) = cell(c) else {
                    return Ok(blank);
                };
                if text.is_empty() {
                    return match blank {
                        Some(_) => Ok(blank),
                        None if REQUIRED.contains(&c) => Err(err(line, Some(c), "is empty".into())),
                        None => Ok(None),
                    };
                }
                let v: f64 = text
                    .parse()
                    .map_err(|_| err(line, Some(c), format!("{text:?} is not a number")))?;
                if !v.is_finite() {
                    return Err(err(
                        line,
                        Some(c),
                        format!("{text:?} is not a finite number"),
                    ));
                }
                Ok(Some(v))
            };
            let id = cell("condition").expect("required").to_string();
            if id.is_empty() {
                return Err(err(line, Some("condition"), "is empty".into()));
            }
            let angle = |c: &str| number(c, None).map(|v| v.expect("required"));
            let posture = Posture {
                mcp: angle("mcp_deg")?,
                pip: angle("pip_deg")?,
                dip: angle("dip_deg")?,
                abd: number("abd_deg", Some(0.0))?.unwrap_or(0.0),
            };
            posture
                .check()
                .map_err(|m| err(line, None, format!("the posture cannot be taken: {m}")))?;
            let mut loads = Loads::new();
            for m in muscles {
                let col = format!("{m}_n");
                let f = number(&col, Some(0.0))?.unwrap_or(0.0);
                if f < 0.0 {
                    return Err(err(line, Some(&col), format!("force {f} N is negative")));
                }
                if f > extensor_model::scene::MAX_FORCE {
                    return Err(err(
                        line,
                        Some(&col),
                        format!("force {f} N is beyond any muscle's"),
                    ));
                }
                loads.insert(m.to_string(), f);
            }
            let structure = cell("structure").expect("required").to_string();
            if !structures.contains(&structure.as_str()) {
                return Err(err(
                    line,
                    Some("structure"),
                    format!(
                        "{structure:?} is not a structure of the model (it has {})",
                        structures.join(", ")
                    ),
                ));
            }
            let strain = angle("strain")?;
            if !(strain > -1.0 && strain < 1.0) {
                return Err(err(
                    line,
                    Some("strain"),
                    format!("{strain} is outside (-1, 1)"),
                ));
            }
            let sd = number("sd", None)?;
            if let Some(s) = sd
                && s < MIN_SD
            {
                return Err(err(
                    line,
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
                        line,
                        Some("n_specimens"),
                        format!("{v} is not a positive integer"),
                    ));
                }
            };
            let c = match condition_index.get(&id) {
                Some(&c) => {
                    let prev = &conditions[c];
                    if prev.posture != posture || prev.loads != loads {
                        return Err(err(
                            line,
                            None,
                            format!(
                                "condition {id:?} has another posture or other forces than on line {}",
                                condition_line[c]
                            ),
                        ));
                    }
                    c
                }
                None => {
                    condition_index.insert(id.clone(), conditions.len());
                    condition_line.push(line);
                    conditions.push(Condition {
                        id: id.clone(),
                        posture,
                        loads,
                    });
                    conditions.len() - 1
                }
            };
            if let Some(prev) = seen.insert((c, structure.clone()), line) {
                return Err(err(
                    line,
                    Some("structure"),
                    format!(
                        "{structure} of condition {id:?} is measured twice (also on line {prev})"
                    ),
                ));
            }
            rows.push(StrainRow {
                line,
                condition: c,
                structure,
                strain,
                sd,
                specimens,
            });
        }
        if rows.is_empty() {
            return Err(err(
                0,
                None,
                "no measurements (the file has a header but no rows)".into(),
            ));
        }
        Ok(StrainData {
            file: file.to_string(),
            comments,
            metadata,
            conditions,
            rows,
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

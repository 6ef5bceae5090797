//! Property-based fuzzing of the identification's inputs: the strain CSV reader
//! (`StrainData::parse`) and the experiment file (`IdentifyExperiment::parse`, then
//! `check_against` the full model). Strain files are generated at random (headers drawn from
//! the real column names and junk; cells of numbers, NaN, inf, empty, quoted, very long,
//! unicode; missing and extra cells; comment and blank lines; `\n`, `\r\n` and `\r` line
//! ends) or mutated from the real `data/strains/synthetic.csv` (lines deleted, duplicated,
//! swapped, cut, commented out; cells replaced, removed, inserted); experiment files are
//! mutated from `experiments/identify.json` (numbers, strings, nulls, deleted keys,
//! duplicated entries, swapped values). What is pinned: no input panics; every rejection is
//! an error whose message starts with the file's name and, for a strain file, names a line
//! of the file (and a bad cell of the real file is reported on its own line and column);
//! every case finishes within a wall-clock budget (2 s by default) and allocates at most a
//! memory budget (256 MiB by default, counted by this binary's global allocator). A case
//! past the hard time limit (15 x the budget) or the hard memory cap (4 x the budget) stops
//! the binary with the input printed on stderr. One more property pins that what `parse`
//! accepts, `to_csv` writes readably (it quotes a cell with a comma, quote, line break or a
//! leading `#`).
//!
//! The number of cases per property is `EXTENSOR_FUZZ_CASES` (default 256, about a second
//! in all); the seed is fixed (so CI always runs the same cases) unless `EXTENSOR_FUZZ_SEED`
//! is set to a number or to `random` (the seed of each property is printed with its
//! results, and with a failure); `EXTENSOR_FUZZ_BUDGET_MS` and `EXTENSOR_FUZZ_MEMORY_MB`
//! change the budgets. A long campaign (the slowest case and the largest allocation of each
//! property are printed with `--nocapture`):
//!
//! ```text
//! EXTENSOR_FUZZ_CASES=100000 EXTENSOR_FUZZ_SEED=random \
//!     cargo test -p extensor-identify --test fuzz_strains -- --nocapture
//! ```
//!
//! in the dev profile, which is optimised and keeps overflow checks and debug assertions (a
//! fuzzer wants them); `--release` runs faster but checks less.
//!
//! Failures are not persisted (`failure_persistence: None`, no `proptest-regressions/`
//! folder): a failure prints the shrunk input (the edits in words, and the panic's
//! location) and the seed, which reproduce it. The budgets and the JSON mutations are shared
//! with `crates/model/tests/fuzz_inputs.rs`, in `crates/model/tests/support/fuzz.rs`.

use std::path::Path;
use std::sync::OnceLock;

use extensor_identify::{IdentifyError, IdentifyExperiment, StrainData};
use extensor_model::network::Model;
use proptest::prelude::*;
use serde_json::Value;

const STRAINS: &str = include_str!("../../../data/strains/synthetic.csv");
const EXPERIMENT: &str = include_str!("../../../experiments/identify.json");

#[path = "../../model/tests/support/fuzz.rs"]
mod fuzz;
use fuzz::*;

// ---------------------------------------------------------------------------------------
// Strain files.
// ---------------------------------------------------------------------------------------

/// The name the strain files are parsed under.
const FILE: &str = "strains.csv";

/// The muscles of the full model: its force columns.
const MUSCLES: [&str; 6] = ["EDC", "UI", "RI", "LU", "FDS", "FDP"];

/// Every column a strain file may have (with the full model's muscles).
const COLUMNS: [&str; 15] = [
    "condition",
    "mcp_deg",
    "pip_deg",
    "dip_deg",
    "abd_deg",
    "EDC_n",
    "UI_n",
    "RI_n",
    "LU_n",
    "FDS_n",
    "FDP_n",
    "structure",
    "strain",
    "sd",
    "n_specimens",
];

/// Column names a strain file must refuse.
const JUNK_COLUMNS: [&str; 14] = [
    "",
    "x",
    "edc_n",
    "EDC",
    "strain ",
    " condition",
    "\"strain\"",
    "\"con\"\"dition\"",
    "ñ_n",
    "_n",
    "Strain",
    "#comment",
    "FOO_n",
    "\"condition,strain\"",
];

fn model() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/models");
        Model::load(&dir.join("full.json")).expect("the full model loads")
    })
}

/// The structures of the full model.
fn structures() -> &'static [&'static str] {
    static NAMES: OnceLock<Vec<&'static str>> = OnceLock::new();
    NAMES.get_or_init(|| {
        let mut v: Vec<&'static str> = model()
            .file
            .strings
            .iter()
            .map(|s| &*s.structure.clone().leak())
            .collect();
        v.sort();
        v.dedup();
        v
    })
}

/// A cell that may break a strain file: numbers in every format, non-numbers, quotes,
/// unicode, very long cells.
fn junk_cell() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => prop::sample::select(vec![
            "NaN", "nan", "inf", "-inf", "infinity", "1e309", "-1e309", "-0", "", " ", "+3",
            "0x10", "1_000", "\"3,5\"", "\"2.9\"", "\"a\"\"b\"", "\"unterminated", "4294967296",
            "4294967295", "1.5", "0", "-1", "1", "7", "5e-324", "1e-300", "0.99999999999",
            "-0.99999999999", "1e4", "10000.1", "110", "110.0000001", "#", "\u{feff}1", "\"\"",
            "a\"b", "c1", "c2", "extensor_medial_band", "no_such_structure", "EDC_n",
        ])
        .prop_map(str::to_string),
        2 => (-200.0f64..200.0).prop_map(|v| format!("{v}")),
        2 => (-1.5f64..1.5).prop_map(|v| format!("{v:e}")),
        1 => any::<f64>().prop_map(|v| format!("{v}")),
        1 => any::<u64>().prop_map(|v| v.to_string()),
        1 => "\\PC{0,12}",
        1 => "[ -~]{0,8}",
        1 => (1usize..100_000).prop_map(|n| "9".repeat(n)),
        1 => (1usize..100_000).prop_map(|n| format!("\"{}\"", "x,".repeat(n))),
    ]
}

/// One measurement of a generated strain file: its condition (0-3; each condition has one
/// posture and one set of forces, so rows of one condition agree), its structure, strain,
/// sd and number of specimens, the cells replaced by junk (by column, cyclically), and how
/// many cells it lacks (< 0) or has too many (> 0).
#[derive(Debug, Clone)]
struct Row {
    condition: usize,
    structure: usize,
    strain: f64,
    sd: f64,
    specimens: u32,
    junk: Vec<(usize, String)>,
    extra: i32,
}

/// A generated strain file.
#[derive(Debug, Clone)]
struct RandomCsv {
    bom: bool,
    eol: &'static str,
    header: Vec<String>,
    /// The ids of the four conditions, as written (quoted or not).
    ids: Vec<String>,
    rows: Vec<Row>,
    /// Comment, blank and indented lines, inserted before the n-th line (cyclically).
    comments: Vec<(usize, String)>,
}

const POSTURES: [[f64; 4]; 4] = [
    [10.0, 10.0, 10.0, 0.0],
    [45.0, 45.0, 10.0, 0.0],
    [90.0, 90.0, 80.0, 0.0],
    [-45.0, 120.0, -30.0, 30.0],
];

impl RandomCsv {
    fn cell(&self, row: &Row, column: &str) -> String {
        let c = row.condition;
        let angle = |k: usize| format!("{}", POSTURES[c][k]);
        match column {
            "condition" => self.ids[c].clone(),
            "mcp_deg" => angle(0),
            "pip_deg" => angle(1),
            "dip_deg" => angle(2),
            "abd_deg" => angle(3),
            "structure" => structures()[row.structure % structures().len()].to_string(),
            "strain" => format!("{:e}", row.strain),
            "sd" => format!("{}", row.sd),
            "n_specimens" => row.specimens.to_string(),
            m if m.ends_with("_n") => {
                let k = MUSCLES.iter().position(|x| m.starts_with(x)).unwrap_or(0);
                format!("{}", if (c + k).is_multiple_of(3) { 0.0 } else { 2.9 })
            }
            _ => "?".into(),
        }
    }

    fn render(&self) -> String {
        let mut lines = vec![self.header.join(",")];
        for row in &self.rows {
            let mut cells: Vec<String> = self.header.iter().map(|h| self.cell(row, h)).collect();
            for (col, junk) in &row.junk {
                if !cells.is_empty() {
                    let n = cells.len();
                    cells[col % n] = junk.clone();
                }
            }
            let want = (cells.len() as i64 + row.extra as i64).max(0) as usize;
            cells.resize(want, "1".into());
            lines.push(cells.join(","));
        }
        for (at, c) in &self.comments {
            let at = at % (lines.len() + 1);
            lines.insert(at, c.clone());
        }
        let mut text = if self.bom {
            "\u{feff}".to_string()
        } else {
            String::new()
        };
        text.push_str(&lines.join(self.eol));
        text.push_str(self.eol);
        text
    }
}

fn header() -> impl Strategy<Value = Vec<String>> {
    let all: Vec<String> = COLUMNS.iter().map(|s| s.to_string()).collect();
    let required: Vec<String> = [
        "condition",
        "mcp_deg",
        "pip_deg",
        "dip_deg",
        "structure",
        "strain",
    ]
    .map(String::from)
    .to_vec();
    let optional: Vec<String> = all
        .iter()
        .filter(|c| !required.contains(c))
        .cloned()
        .collect();
    let any_name = prop::sample::select(
        COLUMNS
            .iter()
            .chain(JUNK_COLUMNS.iter())
            .map(|s| s.to_string())
            .collect::<Vec<_>>(),
    );
    prop_oneof![
        // Every column, in any order.
        6 => Just(all).prop_shuffle(),
        // The required ones and some optional ones, in any order.
        4 => prop::sample::subsequence(optional, 0..=9)
            .prop_map(move |opt| [required.clone(), opt].concat())
            .prop_shuffle(),
        // Anything.
        1 => prop::collection::vec(any_name, 0..18),
    ]
}

fn row() -> impl Strategy<Value = Row> {
    (
        0usize..4,
        any::<usize>(),
        prop_oneof![8 => -0.05f64..0.05, 1 => -1.5f64..1.5],
        prop_oneof![8 => 1e-4f64..0.01, 1 => -0.01f64..0.01],
        prop_oneof![8 => 1u32..10, 1 => any::<u32>()],
        prop_oneof![
            8 => Just(vec![]),
            1 => prop::collection::vec((any::<usize>(), junk_cell()), 1..=2),
        ],
        prop_oneof![80 => Just(0i32), 1 => -2i32..=2, 1 => Just(-100)],
    )
        .prop_map(
            |(condition, structure, strain, sd, specimens, junk, extra)| Row {
                condition,
                structure,
                strain,
                sd,
                specimens,
                junk,
                extra,
            },
        )
}

fn random_csv() -> impl Strategy<Value = RandomCsv> {
    (
        prop::bool::weighted(0.1),
        prop::sample::select(vec!["\n", "\n", "\n", "\r\n", "\r"]),
        header(),
        prop_oneof![
            6 => Just(vec!["c0".to_string(), "c1".into(), "c2".into(), "c3".into()]),
            1 => prop::collection::vec(
                prop::sample::select(vec![
                    "c0", "c1", "\"a,b\"", "\"#x\"", "\"a\"\"b\"", "\"x\ny\"", "ñ", "\" padded \"",
                    "x y", "\"\"",
                ])
                .prop_map(str::to_string),
                4,
            ),
        ],
        prop::collection::vec(row(), 0..12),
        prop::collection::vec(
            (
                any::<usize>(),
                prop::sample::select(vec![
                    "# source: fuzz",
                    "# synthetic: true",
                    "#",
                    "  # indented, so not a comment",
                    "",
                    "   ",
                    "#key:value:more",
                    "# ñ: 😀",
                    "#condition,mcp_deg",
                ])
                .prop_map(str::to_string),
            ),
            0..4,
        ),
    )
        .prop_map(|(bom, eol, header, ids, rows, comments)| RandomCsv {
            bom,
            eol,
            header,
            ids,
            rows,
            comments,
        })
}

/// The largest line number a message about `text` may name (lines end at `\n`, `\r\n` or
/// `\r`).
fn last_line(text: &str) -> u64 {
    let breaks = text.replace("\r\n", "\n").matches(['\n', '\r']).count();
    breaks as u64 + 1
}

/// Parses a strain file: a rejection must be a data error that names the file and a line
/// of it; what is accepted must hold only acceptable values and survive `to_csv`.
fn check_parse(text: &str) -> Result<&'static str, String> {
    match StrainData::parse(text, FILE, structures(), &MUSCLES) {
        Ok(data) => {
            if data.rows.is_empty() {
                return Err("accepted a file without rows".into());
            }
            for r in &data.rows {
                let ok = r.condition < data.conditions.len()
                    && r.strain > -1.0
                    && r.strain < 1.0
                    && r.sd.is_none_or(|s| s > 0.0 && s.is_finite())
                    && r.specimens.is_none_or(|n| n >= 1)
                    && structures().contains(&r.structure.as_str())
                    && r.line >= 1
                    && r.line <= last_line(text);
                if !ok {
                    return Err(format!("accepted a bad row {r:?}"));
                }
            }
            for c in &data.conditions {
                if c.posture.check().is_err() || c.loads.values().any(|f| f.is_nan() || *f < 0.0) {
                    return Err(format!("accepted a bad condition {c:?}"));
                }
            }
            Ok("parsed")
        }
        Err(e @ IdentifyError::Data { .. }) => {
            let IdentifyError::Data { file, line, .. } = &e else {
                unreachable!()
            };
            let message = e.to_string();
            if file != FILE || !message.starts_with(&format!("{FILE}: line {line}")) {
                return Err(format!(
                    "the error {message:?} does not start with the file and line"
                ));
            }
            if *line > last_line(text) {
                return Err(format!(
                    "the error {message:?} names line {line}, past the file's last line {}",
                    last_line(text)
                ));
            }
            Ok("refused")
        }
        Err(e) => Err(format!("a rejection that is not a data error: {e}")),
    }
}

#[test]
fn the_real_strain_file_parses() {
    let data = StrainData::parse(STRAINS, FILE, structures(), &MUSCLES).unwrap();
    assert_eq!(data.rows.len(), 90);
}

#[test]
fn random_strain_files_parse_or_are_refused() {
    model();
    fuzz("random strain files", random_csv(), |csv, record| {
        let text = csv.render();
        let label = format!("strain file {:?}", short_text(&text));
        bounded(record, label, || check_parse(&text))
    });
}

/// A text for the descriptions: itself if short, else its start, its length and a hash.
fn short_text(text: &str) -> String {
    if text.len() <= 2000 {
        text.to_string()
    } else {
        format!(
            "{}... ({} bytes)",
            &text[..boundary(text, 2000)],
            text.len()
        )
    }
}

/// What `to_csv` writes of an accepted file, `parse` reads back the same (conditions,
/// measurements, comments and metadata; line numbers move, as `to_csv` puts the comments
/// first).
fn check_round_trip(text: &str) -> Result<&'static str, String> {
    let Ok(data) = StrainData::parse(text, FILE, structures(), &MUSCLES) else {
        return Ok("refused");
    };
    let written = data.to_csv(&MUSCLES);
    let back = StrainData::parse(&written, FILE, structures(), &MUSCLES).map_err(|e| {
        format!(
            "to_csv wrote {:?}, which reads as: {e}",
            short_text(&written)
        )
    })?;
    let key = |d: &StrainData| {
        let rows: Vec<_> = d
            .rows
            .iter()
            .map(|r| {
                (
                    r.condition,
                    r.structure.clone(),
                    r.strain,
                    r.sd,
                    r.specimens,
                )
            })
            .collect();
        (
            d.conditions.clone(),
            rows,
            d.comments.clone(),
            d.metadata.clone(),
        )
    };
    if key(&data) == key(&back) {
        Ok("read back")
    } else {
        Err(format!(
            "to_csv wrote {:?}, which reads back different",
            short_text(&written)
        ))
    }
}

#[test]
fn accepted_strain_files_survive_to_csv() {
    model();
    fuzz("to_csv round trip", random_csv(), |csv, record| {
        let text = csv.render();
        let label = format!("strain file {:?}", short_text(&text));
        bounded(record, label, || check_round_trip(&text))
    });
}

/// An edit of a text file, by lines and by comma-separated cells (indices cyclic).
#[derive(Debug, Clone)]
enum CsvEdit {
    DeleteLine(usize),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    CommentOut(usize),
    JoinWithNext(usize),
    /// Cut the line at a byte (at a char boundary).
    Truncate(usize, usize),
    InsertText(usize, usize, String),
    SetCell(usize, usize, String),
    DeleteCell(usize, usize),
    InsertCell(usize, usize, String),
}

fn csv_edit() -> impl Strategy<Value = CsvEdit> {
    let line = any::<usize>;
    prop_oneof![
        2 => line().prop_map(CsvEdit::DeleteLine),
        2 => line().prop_map(CsvEdit::DuplicateLine),
        1 => (line(), line()).prop_map(|(a, b)| CsvEdit::SwapLines(a, b)),
        1 => line().prop_map(CsvEdit::CommentOut),
        1 => line().prop_map(CsvEdit::JoinWithNext),
        1 => (line(), any::<usize>()).prop_map(|(l, k)| CsvEdit::Truncate(l, k)),
        1 => (line(), any::<usize>(), prop_oneof![
            prop::sample::select(vec![",", "\"", "\n", "\r", "#", " ", ",,", "\u{0}"])
                .prop_map(str::to_string),
            "\\PC{1,6}",
        ])
            .prop_map(|(l, k, s)| CsvEdit::InsertText(l, k, s)),
        6 => (line(), any::<usize>(), junk_cell()).prop_map(|(l, c, s)| CsvEdit::SetCell(l, c, s)),
        1 => (line(), any::<usize>()).prop_map(|(l, c)| CsvEdit::DeleteCell(l, c)),
        1 => (line(), any::<usize>(), junk_cell()).prop_map(|(l, c, s)| CsvEdit::InsertCell(l, c, s)),
    ]
}

/// Applies the edits to `text`; returns the new text and what was done, in words.
fn edit_csv(text: &str, edits: &[CsvEdit]) -> (String, String) {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut done = Vec::new();
    for e in edits {
        if lines.is_empty() {
            break;
        }
        let n = lines.len();
        match e {
            CsvEdit::DeleteLine(l) => {
                lines.remove(l % n);
                done.push(format!("delete line {}", l % n + 1));
            }
            CsvEdit::DuplicateLine(l) => {
                let copy = lines[l % n].clone();
                lines.insert(l % n, copy);
                done.push(format!("duplicate line {}", l % n + 1));
            }
            CsvEdit::SwapLines(a, b) => {
                lines.swap(a % n, b % n);
                done.push(format!("swap lines {} and {}", a % n + 1, b % n + 1));
            }
            CsvEdit::CommentOut(l) => {
                lines[l % n].insert(0, '#');
                done.push(format!("comment out line {}", l % n + 1));
            }
            CsvEdit::JoinWithNext(l) => {
                if l % n + 1 < n {
                    let next = lines.remove(l % n + 1);
                    lines[l % n].push_str(&next);
                    done.push(format!("join lines {} and {}", l % n + 1, l % n + 2));
                }
            }
            CsvEdit::Truncate(l, k) => {
                let line = &mut lines[l % n];
                let at = boundary(line, k % (line.len() + 1));
                line.truncate(at);
                done.push(format!("cut line {} at byte {at}", l % n + 1));
            }
            CsvEdit::InsertText(l, k, s) => {
                let line = &mut lines[l % n];
                let at = boundary(line, k % (line.len() + 1));
                line.insert_str(at, s);
                done.push(format!("insert {s:?} in line {} at byte {at}", l % n + 1));
            }
            CsvEdit::SetCell(l, c, s) | CsvEdit::InsertCell(l, c, s) => {
                let mut cells: Vec<String> = lines[l % n].split(',').map(str::to_string).collect();
                let m = cells.len();
                if matches!(e, CsvEdit::SetCell(..)) {
                    cells[c % m] = s.clone();
                    done.push(format!(
                        "line {} cell {} = {}",
                        l % n + 1,
                        c % m + 1,
                        short_cell(s)
                    ));
                } else {
                    cells.insert(c % (m + 1), s.clone());
                    done.push(format!(
                        "line {}: insert cell {} = {}",
                        l % n + 1,
                        c % (m + 1) + 1,
                        short_cell(s)
                    ));
                }
                lines[l % n] = cells.join(",");
            }
            CsvEdit::DeleteCell(l, c) => {
                let mut cells: Vec<&str> = lines[l % n].split(',').collect();
                let m = cells.len();
                cells.remove(c % m);
                lines[l % n] = cells.join(",");
                done.push(format!("line {}: delete cell {}", l % n + 1, c % m + 1));
            }
        }
    }
    let mut out = lines.join("\n");
    out.push('\n');
    (out, done.join("; "))
}

fn short_cell(s: &str) -> String {
    if s.len() > 40 {
        format!("{:?}... ({} bytes)", &s[..boundary(s, 40)], s.len())
    } else {
        format!("{s:?}")
    }
}

#[test]
fn mutated_strain_files_parse_or_are_refused() {
    model();
    fuzz(
        "synthetic.csv",
        prop::collection::vec(csv_edit(), 1..=4),
        |edits, record| {
            let (text, desc) = edit_csv(STRAINS, &edits);
            let label = format!("synthetic.csv: {desc}");
            bounded(record, label, || check_parse(&text))
        },
    );
}

/// A cell of the real file that is not a number, in a numeric column of a data line: the
/// error names that line and that column.
#[test]
fn a_bad_cell_is_reported_on_its_line_and_column() {
    model();
    let lines: Vec<&str> = STRAINS.lines().collect();
    let header_at = lines
        .iter()
        .position(|l| l.starts_with("condition,"))
        .expect("a header");
    let header: Vec<&str> = lines[header_at].split(',').collect();
    let numeric: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| !["condition", "structure"].contains(h))
        .map(|(i, _)| i)
        .collect();
    let bad = prop::sample::select(vec![
        "abc", "NaN", "inf", "-inf", "1e309", "--1", "0x1", "2.9.1", "ñ", "\"1\"x",
    ]);
    let strategy = (
        header_at + 1..lines.len(),
        prop::sample::select(numeric),
        bad,
    );
    fuzz("bad cell", strategy, |(at, col, bad), record| {
        let mut edited: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
        let mut cells: Vec<&str> = lines[at].split(',').collect();
        cells[col] = bad;
        edited[at] = cells.join(",");
        let text = edited.join("\n");
        let label = format!(
            "synthetic.csv line {} column {} = {bad:?}",
            at + 1,
            header[col]
        );
        bounded(record, label, || {
            match StrainData::parse(&text, FILE, structures(), &MUSCLES) {
                Err(IdentifyError::Data { line, column, .. })
                    if line == at as u64 + 1 && column.as_deref() == Some(header[col]) =>
                {
                    Ok("refused where it is")
                }
                Err(e) => Err(format!("the error {e} names another place")),
                Ok(_) => Err("accepted".into()),
            }
        })
    });
}

// ---------------------------------------------------------------------------------------
// Experiment files.
// ---------------------------------------------------------------------------------------

/// Parses an experiment file and checks it against the full model: every rejection names
/// the file.
fn check_experiment(text: &str) -> Result<&'static str, String> {
    const NAME: &str = "identify.json";
    let names = |e: IdentifyError| {
        let m = e.to_string();
        if m.starts_with(&format!("{NAME}: ")) {
            Ok(())
        } else {
            Err(format!("the error {m:?} does not start with {NAME:?}"))
        }
    };
    let exp = match IdentifyExperiment::parse(text, NAME) {
        Ok(exp) => exp,
        Err(e) => return names(e).map(|_| "refused"),
    };
    if let Err(e) = exp.check_against(model(), NAME) {
        return names(e).map(|_| "refused against the model");
    }
    let mid: Vec<f64> = exp
        .free
        .iter()
        .map(|p| 0.5 * (p.bounds[0] + p.bounds[1]))
        .collect();
    let params = exp.to_params(model(), &mid);
    match exp.from_params(model(), &params) {
        Ok(x) if x.len() == exp.free.len() => Ok("accepted"),
        Ok(x) => Err(format!(
            "{} values for {} free parameters",
            x.len(),
            exp.free.len()
        )),
        // The midpoint of two accepted corners may still be refused (a pulley between
        // two acceptable radii always fits, but not every combination need).
        Err(_) => Ok("accepted; the midpoint is refused"),
    }
}

#[test]
fn the_real_experiment_file_is_accepted() {
    assert_eq!(check_experiment(EXPERIMENT), Ok("accepted"));
}

#[test]
fn mutated_experiment_files_parse_or_are_refused() {
    model();
    let base: Value = serde_json::from_str(EXPERIMENT).unwrap();
    fuzz("identify.json", mutations(), |ms, record| {
        let (doc, desc) = mutate(&base, &ms);
        let label = format!("identify.json: {desc}");
        bounded(record, label, || check_experiment(&doc.to_string()))
    });
}

//! Strain files as a spreadsheet saves them: a UTF-8 byte-order mark first and CRLF line
//! endings. They must read exactly as the same file saved plainly.

use std::path::Path;

use extensor_identify::data::StrainData;
use extensor_model::network::Model;

const STRAINS: &str = include_str!("../../../data/strains/synthetic.csv");

/// The full model's structure and muscle names, which the parser checks columns against.
fn names() -> (Vec<String>, Vec<String>) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/models");
    let model = Model::load(&dir.join("full.json")).expect("the full model loads");
    let mut structures: Vec<String> = model
        .file
        .strings
        .iter()
        .map(|s| s.structure.clone())
        .collect();
    structures.sort();
    structures.dedup();
    let muscles = model.file.muscles.iter().map(|m| m.name.clone()).collect();
    (structures, muscles)
}

fn parse(text: &str) -> StrainData {
    let (structures, muscles) = names();
    let s: Vec<&str> = structures.iter().map(String::as_str).collect();
    let m: Vec<&str> = muscles.iter().map(String::as_str).collect();
    StrainData::parse(text, "strains.csv", &s, &m).expect("the file parses")
}

/// The committed strains with `# synthetic: true` as their first line, the rest as is.
fn synthetic_first() -> String {
    let body: String = STRAINS
        .lines()
        .filter(|l| l.trim() != "# synthetic: true")
        .map(|l| format!("{l}\n"))
        .collect();
    format!("# synthetic: true\n{body}")
}

#[test]
fn a_bom_and_crlf_file_beginning_synthetic_true_is_reported_synthetic() {
    let plain = synthetic_first();
    let spreadsheet = format!("\u{feff}{}", plain.replace('\n', "\r\n"));
    let data = parse(&spreadsheet);
    assert!(data.is_synthetic(), "metadata: {:?}", data.metadata);
    assert_eq!(
        data.comments.first().map(String::as_str),
        Some("synthetic: true")
    );
}

#[test]
fn a_bom_and_crlf_file_reads_the_same_as_the_plain_file() {
    let plain = synthetic_first();
    let spreadsheet = format!("\u{feff}{}", plain.replace('\n', "\r\n"));
    let (a, b) = (parse(&plain), parse(&spreadsheet));
    assert_eq!(a.metadata, b.metadata);
    assert_eq!(a.comments, b.comments);
    assert_eq!(a.conditions, b.conditions);
    assert_eq!(a.rows, b.rows);
}

//! The repeated-measures data sets of the tests, in long form.

/// Maxwell and Delaney's reaction times (ms): 10 subjects, each in every cell of angle (0,
/// 4, 8 degrees) x noise (absent, present), as R's documentation transcribes them (`?SSD`:
/// "Maxwell and Delaney, p. 497", from Baron and Li's notes on R for psychology
/// experiments). One row per subject, columns 0/absent, 4/absent, 8/absent, 0/present,
/// 4/present, 8/present.
pub const REACTION_TIMES: [[f64; 6]; 10] = [
    [420.0, 420.0, 480.0, 480.0, 600.0, 780.0],
    [420.0, 480.0, 480.0, 360.0, 480.0, 600.0],
    [480.0, 480.0, 540.0, 660.0, 780.0, 780.0],
    [420.0, 540.0, 540.0, 480.0, 780.0, 900.0],
    [540.0, 660.0, 540.0, 480.0, 660.0, 720.0],
    [360.0, 420.0, 360.0, 360.0, 480.0, 540.0],
    [480.0, 480.0, 600.0, 540.0, 720.0, 840.0],
    [480.0, 600.0, 660.0, 540.0, 720.0, 900.0],
    [540.0, 600.0, 540.0, 480.0, 720.0, 780.0],
    [480.0, 420.0, 540.0, 540.0, 660.0, 780.0],
];

/// A long table: response, subject, first factor, second factor (empty for one factor).
pub struct Long {
    pub y: Vec<f64>,
    pub subject: Vec<String>,
    pub a: Vec<String>,
    pub b: Vec<String>,
}

impl Long {
    pub fn subject(&self) -> Vec<&str> {
        self.subject.iter().map(String::as_str).collect()
    }
    pub fn a(&self) -> Vec<&str> {
        self.a.iter().map(String::as_str).collect()
    }
    pub fn b(&self) -> Vec<&str> {
        self.b.iter().map(String::as_str).collect()
    }
}

/// [`REACTION_TIMES`] in long form: angle is factor A, noise factor B.
pub fn reaction_times() -> Long {
    let mut l = Long {
        y: vec![],
        subject: vec![],
        a: vec![],
        b: vec![],
    };
    for (s, row) in REACTION_TIMES.iter().enumerate() {
        for (c, &v) in row.iter().enumerate() {
            l.y.push(v);
            l.subject.push(format!("{}", s + 1));
            l.a.push(["0", "4", "8"][c % 3].to_owned());
            l.b.push(["absent", "present"][c / 3].to_owned());
        }
    }
    l
}

/// NCSS's repeated-measures example (NCSS Statistical Software, Chapter 214 "Repeated
/// Measures Analysis of Variance", "An Example": four drugs, five subjects, reaction times),
/// one row per subject, one column per drug.
pub const DRUGS: [[f64; 4]; 5] = [
    [30.0, 28.0, 16.0, 34.0],
    [14.0, 18.0, 10.0, 22.0],
    [24.0, 20.0, 18.0, 30.0],
    [38.0, 34.0, 20.0, 44.0],
    [26.0, 28.0, 14.0, 30.0],
];

/// A one-factor table in long form from rows of subjects.
pub fn one_way<const K: usize>(rows: &[[f64; K]]) -> Long {
    let mut l = Long {
        y: vec![],
        subject: vec![],
        a: vec![],
        b: vec![],
    };
    for (s, row) in rows.iter().enumerate() {
        for (c, &v) in row.iter().enumerate() {
            l.y.push(v);
            l.subject.push(format!("s{}", s + 1));
            l.a.push(format!("{}", c + 1));
        }
    }
    l
}

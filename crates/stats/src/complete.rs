//! Complete cases of a crossed design: the subjects (e.g. Monte Carlo parameter sets)
//! observed exactly once in every cell, so that a design some of whose observations are
//! missing is balanced again (listwise deletion).

use std::collections::{BTreeMap, HashMap, HashSet};

use crate::error::StatsError;

/// Which observations [`complete_cases`] keeps.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CompleteCases {
    /// Indices of the observations kept, ascending.
    pub kept: Vec<usize>,
    /// The subjects left out, ascending: each misses a cell, or is observed twice in one.
    pub dropped: Vec<u64>,
}

/// The observations of the subjects that are observed exactly once in every cell `(a, b)`
/// in which any subject is observed. `subject`, `a` and `b` give each observation's
/// subject and levels. When every subject has all its observations the result keeps them
/// all; when some miss a few (a solve that failed), keeping only the complete subjects gives
/// every cell the same subjects, so a balanced design stays balanced and its cells stay
/// comparable, at the cost of those subjects' other observations.
///
/// # Errors
///
/// `a` or `b` of another length than `subject`.
pub fn complete_cases(
    subject: &[u64],
    a: &[&str],
    b: &[&str],
) -> Result<CompleteCases, StatsError> {
    for (factor, labels) in [("a", a), ("b", b)] {
        if labels.len() != subject.len() {
            return Err(StatsError::FactorLengthMismatch {
                factor: factor.to_owned(),
                labels: labels.len(),
                observations: subject.len(),
            });
        }
    }
    let cells: HashSet<(&str, &str)> = a.iter().copied().zip(b.iter().copied()).collect();
    let mut seen: BTreeMap<u64, HashMap<(&str, &str), usize>> = BTreeMap::new();
    for ((&s, &i), &j) in subject.iter().zip(a).zip(b) {
        *seen.entry(s).or_default().entry((i, j)).or_default() += 1;
    }
    let dropped: Vec<u64> = seen
        .iter()
        .filter(|(_, counts)| counts.len() != cells.len() || counts.values().any(|&c| c != 1))
        .map(|(&s, _)| s)
        .collect();
    let kept = (0..subject.len())
        .filter(|&k| dropped.binary_search(&subject[k]).is_err())
        .collect();
    Ok(CompleteCases { kept, dropped })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::two_way_anova;

    /// 3 x 2 cells, subjects 0..4 observed once in each.
    fn design() -> (Vec<u64>, Vec<&'static str>, Vec<&'static str>, Vec<f64>) {
        let (mut s, mut a, mut b, mut y) = (vec![], vec![], vec![], vec![]);
        for subject in 0..4u64 {
            for (i, ai) in ["x", "y", "z"].into_iter().enumerate() {
                for (j, bj) in ["p", "q"].into_iter().enumerate() {
                    s.push(subject);
                    a.push(ai);
                    b.push(bj);
                    y.push((subject * 7 + i as u64 * 3 + j as u64) as f64 % 5.0);
                }
            }
        }
        (s, a, b, y)
    }

    #[test]
    fn a_complete_design_keeps_everything() {
        let (s, a, b, _) = design();
        let c = complete_cases(&s, &a, &b).unwrap();
        assert_eq!(c.kept, (0..s.len()).collect::<Vec<_>>());
        assert!(c.dropped.is_empty());
    }

    /// One missing observation drops its subject from every cell; the ANOVA of what is kept
    /// is that of the design without the subject, bit for bit.
    #[test]
    fn a_missing_observation_drops_its_subject() {
        let (s, a, b, y) = design();
        let missing = 2 * 6 + 3; // subject 2, cell (y, q)
        let keep = |k: &usize| *k != missing;
        let pick = |v: &[&'static str]| -> Vec<&'static str> {
            (0..v.len()).filter(keep).map(|k| v[k]).collect()
        };
        let s2: Vec<u64> = (0..s.len()).filter(keep).map(|k| s[k]).collect();
        let (a2, b2) = (pick(&a), pick(&b));
        let y2: Vec<f64> = (0..y.len()).filter(keep).map(|k| y[k]).collect();
        assert!(
            two_way_anova(&y2, &a2, &b2, "a", "b").is_err(),
            "unbalanced"
        );
        let c = complete_cases(&s2, &a2, &b2).unwrap();
        assert_eq!(c.dropped, [2]);
        assert_eq!(c.kept.len(), 3 * 6);
        assert!(c.kept.iter().all(|&k| s2[k] != 2));
        let yk: Vec<f64> = c.kept.iter().map(|&k| y2[k]).collect();
        let ak: Vec<&str> = c.kept.iter().map(|&k| a2[k]).collect();
        let bk: Vec<&str> = c.kept.iter().map(|&k| b2[k]).collect();
        let without: Vec<usize> = (0..s.len()).filter(|&k| s[k] != 2).collect();
        let yw: Vec<f64> = without.iter().map(|&k| y[k]).collect();
        let aw: Vec<&str> = without.iter().map(|&k| a[k]).collect();
        let bw: Vec<&str> = without.iter().map(|&k| b[k]).collect();
        assert_eq!(
            two_way_anova(&yk, &ak, &bk, "a", "b").unwrap(),
            two_way_anova(&yw, &aw, &bw, "a", "b").unwrap()
        );
    }

    #[test]
    fn a_duplicated_observation_drops_its_subject_and_lengths_are_checked() {
        let (mut s, mut a, mut b, _) = design();
        s.push(1);
        a.push("x");
        b.push("p");
        assert_eq!(complete_cases(&s, &a, &b).unwrap().dropped, [1]);
        assert!(complete_cases(&s, &a[1..], &b).is_err());
    }
}

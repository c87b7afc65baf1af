//! The colour-science reference fixture (`reference/reference.csv`, made by
//! `reference/make_reference.py`), embedded for the tests.

use crate::Xyz;

const TEXT: &str = include_str!("../reference/reference.csv");

/// The second fixture (`reference/horseshoe.csv`, made by
/// `reference/make_horseshoe_reference.py`): both observers' horseshoe exits, Sprague
/// resampling.
const HORSESHOE: &str = include_str!("../reference/horseshoe.csv");

/// The fields after the tag of every record with `tag` (in either fixture file).
pub(crate) fn records(tag: &str) -> Vec<Vec<&'static str>> {
    let v: Vec<Vec<&str>> = TEXT
        .lines()
        .chain(HORSESHOE.lines())
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| {
            let mut f = l.split(',');
            (f.next() == Some(tag)).then(|| f.collect())
        })
        .collect();
    assert!(!v.is_empty(), "no fixture records tagged {tag}");
    v
}

/// Parses a fixture number (Python `repr`, including `nan`).
pub(crate) fn num(s: &str) -> f64 {
    s.parse()
        .unwrap_or_else(|_| panic!("bad fixture number {s:?}"))
}

/// Three consecutive fields as XYZ.
pub(crate) fn xyz(f: &[&str]) -> Xyz {
    Xyz::new(num(f[0]), num(f[1]), num(f[2]))
}

/// Nine consecutive fields as a row-major matrix.
pub(crate) fn mat(f: &[&str]) -> crate::mat3::Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| num(f[3 * i + j])))
}

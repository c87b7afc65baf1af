//! Test-only access to the scipy reference values in `reference/scipy_reference.txt`
//! (produced by `reference/scipy_reference.py`, embedded at compile time).

use std::collections::HashMap;

const TEXT: &str = include_str!("../reference/scipy_reference.txt");

/// One `eval` record: `(x, y, dy)` (dy is NaN when the script did not record it).
pub type Sample = (f64, f64, f64);

pub struct Reference {
    data: HashMap<(String, String), Vec<f64>>,
    evals: HashMap<String, Vec<Sample>>,
}

fn num(s: &str) -> f64 {
    match s {
        "nan" => f64::NAN,
        _ => s.parse().expect("reference float"),
    }
}

pub fn load() -> Reference {
    let mut data = HashMap::new();
    let mut evals: HashMap<String, Vec<Sample>> = HashMap::new();
    for line in TEXT.lines() {
        let f: Vec<&str> = line.split_whitespace().collect();
        match f.first() {
            Some(&"data") => {
                data.insert(
                    (f[1].to_string(), f[2].to_string()),
                    f[3..].iter().map(|s| num(s)).collect(),
                );
            }
            Some(&"eval") => {
                evals
                    .entry(f[1].to_string())
                    .or_default()
                    .push((num(f[2]), num(f[3]), num(f[4])))
            }
            _ => {}
        }
    }
    Reference { data, evals }
}

impl Reference {
    pub fn data(&self, set: &str, field: &str) -> &[f64] {
        &self.data[&(set.to_string(), field.to_string())]
    }
    pub fn evals(&self, case: &str) -> &[Sample] {
        let v = &self.evals[case];
        assert!(v.len() > 10, "{case}: too few reference samples");
        v
    }
}

/// Asserts |ours − scipy| ≤ 1e-12 (absolute; the reference values are O(1)–O(10), so this is
/// ~1e3–1e4 ulp: room for the different but equally stable evaluation orders, while any
/// algorithmic difference, e.g. an end condition, shows up at 1e-3 or more).
pub fn assert_close(case: &str, x: f64, ours: f64, theirs: f64) {
    assert!(
        (ours - theirs).abs() <= 1e-12,
        "{case} at x = {x}: ours {ours:e}, scipy {theirs:e}, diff {:e}",
        ours - theirs
    );
}

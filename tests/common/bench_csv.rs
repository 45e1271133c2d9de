//! `bench`'s results.csv read back, and two runs' error columns compared: what a merge of
//! shards must reproduce of a one-process sweep (timings differ run to run; errors do not).

use std::collections::HashMap;
use std::path::Path;

pub type Row = HashMap<String, String>;

/// The header and the rows, each by column name.
pub fn rows(path: &Path) -> (Vec<String>, Vec<Row>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header: Vec<String> = split(lines.next().expect("a header"));
    let rows = lines
        .map(|l| header.iter().cloned().zip(split(l)).collect())
        .collect();
    (header, rows)
}

/// One CSV line's fields (quoted fields hold commas, never quotes, in this file).
fn split(line: &str) -> Vec<String> {
    let mut fields = vec![String::new()];
    let mut quoted = false;
    for c in line.chars() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => fields.push(String::new()),
            c => fields.last_mut().unwrap().push(c),
        }
    }
    fields
}

/// The columns that do not depend on timing: the case, the program, the machine and every
/// error measure.
pub fn is_untimed(column: &str) -> bool {
    !(column.ends_with("_ms") || column.contains("_ms_") || column == "ratio_to_floor")
}

/// Two results.csv files have the same rows in the same order, every untimed column equal,
/// every row naming its machine, and some error that is not zero (so empty or all-zero files
/// cannot pass). Returns the number of rows.
#[track_caller]
pub fn assert_same_errors(a: &Path, b: &Path) -> usize {
    let (header, left) = rows(a);
    let (other_header, right) = rows(b);
    assert_eq!(header, other_header, "{} and {}", a.display(), b.display());
    assert_eq!(
        left.len(),
        right.len(),
        "{} and {}",
        a.display(),
        b.display()
    );
    for column in ["device", "driver", "cpu", "build", "interior_rmse", "ssim"] {
        assert!(header.iter().any(|h| h == column), "no {column} column");
    }
    let untimed: Vec<&String> = header.iter().filter(|c| is_untimed(c)).collect();
    for (l, r) in left.iter().zip(&right) {
        for c in &untimed {
            assert_eq!(
                l[*c], r[*c],
                "column {c} of {} {}",
                l["geometry"], l["program"]
            );
        }
        assert!(!l["device"].is_empty() && !l["cpu"].is_empty());
    }
    assert!(left
        .iter()
        .any(|r| r["interior_rmse"].parse::<f64>().is_ok_and(|e| e > 1e-3)));
    left.len()
}

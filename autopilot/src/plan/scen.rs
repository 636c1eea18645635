//! Moving AI scenario files (`.scen`, version 1) and running their queries with octile
//! semantics (straight 1, diagonal √2, no corner cutting): the benchmark that proves the grid
//! search optimal.
//!
//! Each line after `version 1` holds, tab separated: bucket, map file, map width, map height,
//! start x, start y, goal x, goal y, optimal length (x = column, y = row, row 0 on top).

use super::astar::{GridAstar, Passable, SearchError};

/// One query of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenEntry {
    /// Bucket (difficulty group).
    pub bucket: u32,
    /// Map file name as written in the scenario.
    pub map: String,
    /// Map width the scenario was made for.
    pub width: usize,
    /// Map height the scenario was made for.
    pub height: usize,
    /// Start (x = column, y = row).
    pub start: (usize, usize),
    /// Goal (x = column, y = row).
    pub goal: (usize, usize),
    /// Listed optimal length (0 = unreachable pair or start = goal).
    pub optimal: f64,
}

/// Why a scenario file could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ScenError {
    /// The first line is not `version 1` (or `version 1.0`).
    #[error("line 1: expected `version 1`, found {0:?}")]
    Version(String),
    /// A line has the wrong number of fields.
    #[error("line {line}: expected 9 tab-separated fields, found {found}")]
    Fields {
        /// 1-based line number.
        line: usize,
        /// Fields found.
        found: usize,
    },
    /// A field does not parse.
    #[error("line {line}: bad {field} {text:?}")]
    Number {
        /// 1-based line number.
        line: usize,
        /// Field name.
        field: &'static str,
        /// The text.
        text: String,
    },
}

/// Parses a whole `.scen` text.
///
/// # Errors
/// [`ScenError`] naming the line and field.
pub fn parse(text: &str) -> Result<Vec<ScenEntry>, ScenError> {
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, l))
            if matches!(
                l.split_whitespace().collect::<Vec<_>>()[..],
                ["version", "1" | "1.0"]
            ) => {}
        Some((_, l)) => return Err(ScenError::Version(l.to_string())),
        None => return Err(ScenError::Version(String::new())),
    }
    let mut out = Vec::new();
    for (i, line) in lines {
        let line_no = i + 1;
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split('\t').collect();
        // Some files separate with spaces; accept any whitespace if tabs give the wrong count.
        let f = if f.len() == 9 {
            f
        } else {
            line.split_whitespace().collect()
        };
        if f.len() != 9 {
            return Err(ScenError::Fields {
                line: line_no,
                found: f.len(),
            });
        }
        let num = |k: usize, field: &'static str| -> Result<usize, ScenError> {
            f[k].trim().parse().map_err(|_| ScenError::Number {
                line: line_no,
                field,
                text: f[k].to_string(),
            })
        };
        let optimal: f64 = f[8].trim().parse().map_err(|_| ScenError::Number {
            line: line_no,
            field: "optimal length",
            text: f[8].to_string(),
        })?;
        if !(optimal.is_finite() && optimal >= 0.0) {
            return Err(ScenError::Number {
                line: line_no,
                field: "optimal length",
                text: f[8].to_string(),
            });
        }
        out.push(ScenEntry {
            bucket: u32::try_from(num(0, "bucket")?).unwrap_or(u32::MAX),
            map: f[1].trim().to_string(),
            width: num(2, "width")?,
            height: num(3, "height")?,
            start: (num(4, "start x")?, num(5, "start y")?),
            goal: (num(6, "goal x")?, num(7, "goal y")?),
            optimal,
        });
    }
    Ok(out)
}

/// How one query came out against its listed length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    /// Found a path whose length matches the listed optimum within the tolerance.
    Match {
        /// Our length.
        length: f64,
        /// Listed length.
        listed: f64,
    },
    /// Found a path of a different length (or none where one is listed).
    Mismatch {
        /// Our length (`None`: we found no path).
        length: Option<f64>,
        /// Listed length.
        listed: f64,
    },
    /// Listed 0 with start = goal.
    Trivial,
    /// Listed 0 and we find no path either.
    Unreachable,
    /// Start or goal outside the map or blocked (the scenario does not fit the map).
    BadQuery(SearchError),
}

/// Absolute length tolerance of a match (the files list 8 significant digits).
pub const TOLERANCE: f64 = 1e-3;

/// Runs one query on a `width × height` passable mask (row-major, row 0 on top). Loads the
/// mask into the search each time; for many queries on one map use a [`Solver`].
pub fn solve(
    astar: &mut GridAstar,
    passable: &[bool],
    width: usize,
    height: usize,
    e: &ScenEntry,
) -> Verdict {
    if astar.size() != (height, width) {
        astar.resize(height, width);
    }
    judge(width, height, e, |s, g| {
        astar.search(&Passable(passable), s, g)
    })
}

/// A map loaded once into the search, for many queries.
#[derive(Debug, Clone)]
pub struct Solver {
    astar: GridAstar,
    width: usize,
    height: usize,
}

impl Solver {
    /// Loads a `width × height` passable mask (row-major, row 0 on top; cells missing from
    /// a short mask are blocked).
    #[must_use]
    pub fn new(passable: &[bool], width: usize, height: usize) -> Self {
        let mut astar = GridAstar::new(height, width);
        astar.prepare(&Passable(passable));
        Self {
            astar,
            width,
            height,
        }
    }

    /// Runs one query (as [`solve`]).
    pub fn solve(&mut self, e: &ScenEntry) -> Verdict {
        let astar = &mut self.astar;
        judge(self.width, self.height, e, |s, g| {
            astar.search_prepared(s, g)
        })
    }

    /// The search, holding the path of the last query.
    #[must_use]
    pub fn astar(&self) -> &GridAstar {
        &self.astar
    }
}

/// Checks the query against the map, runs it with `search(start, goal)` and judges the length.
fn judge(
    width: usize,
    height: usize,
    e: &ScenEntry,
    search: impl FnOnce(usize, usize) -> Result<super::astar::SearchStats, SearchError>,
) -> Verdict {
    if e.start.0 >= width || e.goal.0 >= width || e.start.1 >= height || e.goal.1 >= height {
        return Verdict::BadQuery(SearchError::StartOutside(
            e.start.1 * width + e.start.0,
            width * height,
        ));
    }
    let s = e.start.1 * width + e.start.0;
    let g = e.goal.1 * width + e.goal.0;
    if e.optimal == 0.0 && s == g {
        return Verdict::Trivial;
    }
    match search(s, g) {
        Ok(st) if e.optimal > 0.0 && (st.cost - e.optimal).abs() <= TOLERANCE => Verdict::Match {
            length: st.cost,
            listed: e.optimal,
        },
        Ok(st) => Verdict::Mismatch {
            length: Some(st.cost),
            listed: e.optimal,
        },
        Err(SearchError::Unreachable) if e.optimal == 0.0 => Verdict::Unreachable,
        Err(SearchError::Unreachable) => Verdict::Mismatch {
            length: None,
            listed: e.optimal,
        },
        Err(err) => Verdict::BadQuery(err),
    }
}

/// Tally of a scenario run (the CLI's JSON line).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct Summary {
    /// Entries run.
    pub queries: usize,
    /// Entries whose length matched.
    pub solved: usize,
    /// Entries whose length did not match (or that found no path where one is listed).
    pub mismatches: usize,
    /// Largest |our length − listed| over the entries with a path on both sides.
    pub max_abs_error: f64,
    /// Median time per query [µs] (of the times passed to [`Summary::add`]).
    pub median_us: f64,
    /// 99th percentile time per query [µs].
    pub p99_us: f64,
    /// Entries listed with length 0 and start = goal.
    pub trivial: usize,
    /// Entries listed with length 0 that have no path (we agree).
    pub unreachable: usize,
    /// Entries that do not fit the map (outside or blocked start/goal).
    pub bad_queries: usize,
    #[serde(skip)]
    times_us: Vec<f64>,
}

impl Summary {
    /// Counts one verdict and its run time [µs].
    pub fn add(&mut self, v: &Verdict, time_us: f64) {
        self.queries += 1;
        self.times_us.push(time_us);
        match *v {
            Verdict::Match { length, listed } => {
                self.solved += 1;
                self.max_abs_error = self.max_abs_error.max((length - listed).abs());
            }
            Verdict::Mismatch { length, listed } => {
                self.mismatches += 1;
                if let Some(l) = length {
                    self.max_abs_error = self.max_abs_error.max((l - listed).abs());
                }
            }
            Verdict::Trivial => self.trivial += 1,
            Verdict::Unreachable => self.unreachable += 1,
            Verdict::BadQuery(_) => self.bad_queries += 1,
        }
    }

    /// Fills the median and 99th percentile from the recorded times.
    pub fn finish(&mut self) {
        let mut t = self.times_us.clone();
        t.sort_by(f64::total_cmp);
        let pick = |q: f64| {
            if t.is_empty() {
                0.0
            } else {
                t[((t.len() - 1) as f64 * q).round() as usize]
            }
        };
        self.median_us = pick(0.5);
        self.p99_us = pick(0.99);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_rejects() {
        let t = "version 1\n0\tarena.map\t49\t49\t1\t11\t1\t12\t1\n0\tarena.map\t49\t49\t1\t13\t4\t12\t3.41421\n";
        let v = parse(t).unwrap();
        assert_eq!(v.len(), 2);
        assert_eq!(v[1].start, (1, 13));
        assert_eq!(v[1].goal, (4, 12));
        assert!((v[1].optimal - 3.41421).abs() < 1e-12);
        assert!(matches!(parse("version 2\n"), Err(ScenError::Version(_))));
        assert_eq!(
            parse("version 1\n0\ta\t1\n"),
            Err(ScenError::Fields { line: 2, found: 3 })
        );
        assert!(matches!(
            parse("version 1\n0\ta\t4\t4\t1\tx\t1\t1\t1\n"),
            Err(ScenError::Number {
                line: 2,
                field: "start y",
                ..
            })
        ));
        assert!(matches!(
            parse("version 1\n0\ta\t4\t4\t1\t1\t1\t1\tNaN\n"),
            Err(ScenError::Number { .. })
        ));
    }

    #[test]
    fn verdicts() {
        // 3×2: ". # ." / ". # ." — left and right halves disconnected.
        let pass = [true, false, true, true, false, true];
        let mut a = GridAstar::new(2, 3);
        let e = |s, g, opt| ScenEntry {
            bucket: 0,
            map: "m".into(),
            width: 3,
            height: 2,
            start: s,
            goal: g,
            optimal: opt,
        };
        assert_eq!(
            solve(&mut a, &pass, 3, 2, &e((0, 0), (0, 1), 1.0)),
            Verdict::Match {
                length: 1.0,
                listed: 1.0
            }
        );
        assert_eq!(
            solve(&mut a, &pass, 3, 2, &e((0, 0), (0, 0), 0.0)),
            Verdict::Trivial
        );
        assert_eq!(
            solve(&mut a, &pass, 3, 2, &e((0, 0), (2, 0), 0.0)),
            Verdict::Unreachable
        );
        assert!(matches!(
            solve(&mut a, &pass, 3, 2, &e((0, 0), (0, 1), 2.0)),
            Verdict::Mismatch { .. }
        ));
        assert!(matches!(
            solve(&mut a, &pass, 3, 2, &e((0, 0), (2, 1), 3.0)),
            Verdict::Mismatch { length: None, .. }
        ));
        assert!(matches!(
            solve(&mut a, &pass, 3, 2, &e((1, 0), (0, 0), 1.0)),
            Verdict::BadQuery(_)
        ));
        // The prepared solver gives the same verdicts.
        let mut solver = Solver::new(&pass, 3, 2);
        for (s, g, opt) in [
            ((0, 0), (0, 1), 1.0),
            ((0, 0), (0, 0), 0.0),
            ((0, 0), (2, 0), 0.0),
            ((0, 0), (0, 1), 2.0),
            ((0, 0), (2, 1), 3.0),
            ((1, 0), (0, 0), 1.0),
            ((5, 0), (0, 0), 1.0),
        ] {
            let q = e(s, g, opt);
            assert_eq!(solver.solve(&q), solve(&mut a, &pass, 3, 2, &q), "{q:?}");
        }
    }
}

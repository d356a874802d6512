//! A run's JSON or CSV written in parts, each covering at most a given number of samples, whose
//! concatenation is exactly [`RunResult::to_json`]`.to_string()` or [`RunResult::to_csv`].
//!
//! An hour at 1 kHz is 3.6 M samples: its CSV is about a gigabyte, over the longest string a
//! browser holds (V8: 2²⁹ − 24 characters), and its JSON as one `serde_json::Value` tree takes
//! several times that in memory. The page's worker sends the parts one by one and the page
//! joins them into a Blob; the CLI writes them to stdout as they come.

use crate::report::RunResult;
use crate::sim::Trace;
use serde::Serialize;
use serde_json::Value;

/// Which text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Json,
    Csv,
}

/// One key of the JSON object: its whole value at once, or one element per sample.
enum Field {
    Whole(Value),
    Flat(fn(&Trace, usize) -> Value, usize),
    Rows(fn(&Trace) -> &Vec<Vec<f64>>, usize),
}

/// The next part of a run's text; [`Export::next`] returns `None` after the last one.
pub struct Export {
    format: Format,
    rows: usize,
    /// JSON: keys in the order serde_json's sorted map writes them.
    fields: Vec<(&'static str, Field)>,
    field: usize,
    /// Next sample of the current array field (JSON) or the next CSV row.
    from: usize,
    done: bool,
}

impl Export {
    /// Parts of at most `rows` samples (at least 1).
    pub fn new(r: &RunResult, format: Format, rows: usize) -> Self {
        let fields = match format {
            Format::Json => json_fields(r),
            Format::Csv => Vec::new(),
        };
        Self {
            format,
            rows: rows.max(1),
            fields,
            field: 0,
            from: 0,
            done: false,
        }
    }

    pub fn next(&mut self, r: &RunResult) -> Option<String> {
        if self.done {
            return None;
        }
        let mut out = String::new();
        match self.format {
            Format::Csv => {
                if self.from == 0 {
                    out.push_str(&r.csv_header());
                }
                let to = (self.from + self.rows).min(r.trace.len());
                r.csv_rows(self.from, to, &mut out);
                self.from = to;
                self.done = to >= r.trace.len();
            }
            Format::Json => self.json_part(r, &mut out),
        }
        Some(out)
    }

    /// Whole fields and array elements up to `rows` samples' worth, then the closing brace.
    fn json_part(&mut self, r: &RunResult, out: &mut String) {
        let mut buf = Vec::new();
        let mut budget = self.rows;
        while self.field < self.fields.len() && budget > 0 {
            let (key, f) = &self.fields[self.field];
            if self.from == 0 {
                out.push(if self.field == 0 { '{' } else { ',' });
                buf.clear();
                serde_json::to_writer(&mut buf, key).expect("a key serialises");
                out.push_str(std::str::from_utf8(&buf).expect("JSON is UTF-8"));
                out.push(':');
            }
            let len = match f {
                Field::Whole(v) => {
                    out.push_str(&v.to_string());
                    self.field += 1;
                    continue;
                }
                Field::Flat(_, n) | Field::Rows(_, n) => *n,
            };
            if self.from == 0 {
                out.push('[');
            }
            let to = (self.from + budget).min(len);
            buf.clear();
            for k in self.from..to {
                if k > 0 {
                    buf.push(b',');
                }
                match f {
                    Field::Flat(get, _) => serde_json::to_writer(&mut buf, &get(&r.trace, k)),
                    // Element by element, as serde_json writes a Vec (no row vector per
                    // sample: an hour's export is 25 M rows).
                    Field::Rows(cols, _) => {
                        buf.push(b'[');
                        for (i, c) in cols(&r.trace).iter().enumerate() {
                            if i > 0 {
                                buf.push(b',');
                            }
                            serde_json::to_writer(&mut buf, &c[k]).expect("numbers serialise");
                        }
                        buf.push(b']');
                        Ok(())
                    }
                    Field::Whole(_) => unreachable!(),
                }
                .expect("numbers serialise");
            }
            out.push_str(std::str::from_utf8(&buf).expect("JSON is UTF-8"));
            budget -= to - self.from;
            self.from = to;
            if to >= len {
                out.push(']');
                self.field += 1;
                self.from = 0;
            }
        }
        if self.field >= self.fields.len() {
            if self.fields.is_empty() {
                out.push('{');
            }
            out.push('}');
            self.done = true;
        }
    }
}

fn value<T: Serialize>(v: T) -> Value {
    serde_json::to_value(v).expect("serialisable")
}

/// `RunResult::to_json`'s keys and values, sorted as serde_json's map writes them, the
/// per-sample arrays as fields written element by element.
fn json_fields(r: &RunResult) -> Vec<(&'static str, Field)> {
    let n = r.trace.len();
    let tr = &r.trace;
    let mut f: Vec<(&'static str, Field)> = vec![
        ("plant", Field::Whole(value(&r.config.plant))),
        ("controller", Field::Whole(value(&r.config.controller))),
        ("scenario", Field::Whole(value(&r.config.scenario))),
        ("params", Field::Whole(r.params.clone())),
        ("names", Field::Whole(value(&r.names))),
        ("t", Field::Flat(|t, k| value(t.t[k]), tr.t.len())),
        ("state", Field::Rows(|t| &t.state, n)),
        ("output", Field::Rows(|t| &t.output, n)),
        ("reference", Field::Rows(|t| &t.reference, n)),
        ("input", Field::Rows(|t| &t.input, n)),
        ("command", Field::Rows(|t| &t.command, n)),
        ("torque", Field::Rows(|t| &t.torque, n)),
        (
            "solve_time_us",
            Field::Flat(|t, k| value(t.solve_time_us[k]), tr.solve_time_us.len()),
        ),
        (
            "iterations",
            Field::Flat(|t, k| value(t.iterations[k]), tr.iterations.len()),
        ),
        (
            "unsolved",
            Field::Flat(|t, k| value(t.unsolved[k]), tr.unsolved.len()),
        ),
        ("metrics", Field::Whole(value(&r.metrics))),
        ("status", Field::Whole(r.status_json())),
    ];
    if !tr.signals.is_empty() {
        f.push(("signals", Field::Rows(|t| &t.signals, n)));
    }
    if !tr.running_cost.is_empty() {
        f.push((
            "running_cost",
            Field::Flat(|t, k| value(t.running_cost[k]), tr.running_cost.len()),
        ));
    }
    f.sort_by_key(|(k, _)| *k);
    f
}

/// The whole text at once, from the parts (the CLI's `run` output).
pub fn write_all(
    r: &RunResult,
    format: Format,
    w: &mut impl std::io::Write,
) -> std::io::Result<()> {
    let mut e = Export::new(r, format, 1 << 14);
    while let Some(p) = e.next(r) {
        w.write_all(p.as_bytes())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::RunConfig;

    fn joined(r: &RunResult, format: Format, rows: usize) -> (String, usize) {
        let mut e = Export::new(r, format, rows);
        let mut s = String::new();
        let mut parts = 0;
        while let Some(p) = e.next(r) {
            s.push_str(&p);
            parts += 1;
        }
        (s, parts)
    }

    /// The parts join to the one-piece texts byte for byte, at any part size, for runs with
    /// and without controller signals and a running cost (the optional keys sort among the
    /// others), and a run that diverged.
    #[test]
    fn parts_join_to_the_whole_text() {
        let runs = [
            (
                "triple-pendulum",
                "lqr",
                "regulate",
                vec![("sim.duration", "0.3"), ("sim.noise", "0.001")],
            ),
            (
                "hybrid-pam",
                "ilqg-mpc",
                "step",
                vec![("sim.duration", "0.05")],
            ),
            (
                "soft-joint",
                "pid",
                "step",
                vec![("sim.duration", "0.2"), ("controller.kp", "1e6")],
            ),
        ];
        for (plant, ctrl, scen, set) in runs {
            let mut c = RunConfig::new(plant, ctrl, scen);
            c.set = set
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect();
            let r = crate::report::run(c).unwrap();
            let n = r.trace.len();
            assert!(n > 10);
            let (json, csv) = (r.to_json().to_string(), r.to_csv());
            for rows in [1, 7, n - 1, n, 1 << 14] {
                let (j, parts) = joined(&r, Format::Json, rows);
                assert_eq!(j, json, "{plant}/{ctrl} JSON in parts of {rows}");
                if rows == 1 {
                    assert!(parts >= 10 * n, "{parts} parts"); // ten per-sample arrays at least
                }
                let (c, parts) = joined(&r, Format::Csv, rows);
                assert_eq!(c, csv, "{plant}/{ctrl} CSV in parts of {rows}");
                assert_eq!(parts, n.div_ceil(rows));
            }
        }
    }
}

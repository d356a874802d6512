//! Claims: what a paper says, as data beside the experiment that tests it, with a verdict
//! computed from that experiment's runs.
//!
//! A [`Claim`] quotes the paper (shortened) and cites where it says so, states the paper's
//! value (a number, a range, a bound or an ordering: [`Expect`]), and says how our number is
//! read from the experiment's report ([`Ours`]: a summary column of a variant, a ratio or
//! difference of two, or whether a run stayed stable). The verdict is computed wherever the
//! report is built ([`super::summarise`]): in the CLI, the page's worker pool and the tests.
//! Nothing of ours is typed in.
//!
//! A claim that does not hold carries our account of why, as one of four kinds
//! ([`ReasonKind`]); it is shown only while the verdict is not `holds`. A claim whose verdict
//! is not `holds` and that has no recorded reason is reported as a `defect`, which the tests
//! refuse. A claim's `role` is `calibration` when an unstated parameter was fitted to it
//! (`paperN-calibrate`): those do not count as reproduced. Every other claim is a prediction.

use super::Experiment;
use serde::Serialize;
use serde_json::{json, Value};

/// Whether a claim was used to fit unstated parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// A calibration target: fitted, so it does not count as reproduced.
    Calibration,
    /// Everything else: computed from the model with nothing fitted to it.
    Prediction,
}

/// Why a claim does not hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReasonKind {
    /// It holds for some plausible value of a parameter the paper does not give.
    UnstatedParameter,
    /// It holds for no plausible value: the paper's own model cannot produce it.
    Unreachable,
    /// The paper does not say how it measured.
    MetricUndefined,
    /// Ours. Never allowed to remain.
    Defect,
}

impl ReasonKind {
    pub const ALL: [ReasonKind; 4] = [
        ReasonKind::UnstatedParameter,
        ReasonKind::Unreachable,
        ReasonKind::MetricUndefined,
        ReasonKind::Defect,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            ReasonKind::UnstatedParameter => "unstated-parameter",
            ReasonKind::Unreachable => "unreachable",
            ReasonKind::MetricUndefined => "metric-undefined",
            ReasonKind::Defect => "defect",
        }
    }
}

/// A summary value: (variant label, column key) of the claim's experiment.
pub type Cell = (&'static str, &'static str);

/// How our number is read from the experiment's report.
#[derive(Clone, Copy, Debug, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Ours {
    /// A column's value for a variant, in the column's unit.
    Value(Cell),
    /// a / b (an ordering such as "planar ≪ 2-state": the ratio of the two).
    Ratio(Cell, Cell),
    /// a − b (a claim stated as a difference).
    Difference(Cell, Cell),
    /// 1 when the variant's runs all finished, 0 when one diverged ("stable").
    Finished(&'static str),
    /// The rank of `variant` by `column` among itself and `others`, smallest first (1: the
    /// least settling time of them all; ties share the better rank).
    Rank {
        column: &'static str,
        variant: &'static str,
        others: &'static [&'static str],
    },
}

impl Ours {
    fn cells(&self) -> Vec<Cell> {
        match *self {
            Ours::Value(a) => vec![a],
            Ours::Ratio(a, b) | Ours::Difference(a, b) => vec![a, b],
            Ours::Finished(_) => vec![],
            Ours::Rank {
                column,
                variant,
                others,
            } => std::iter::once(variant)
                .chain(others.iter().copied())
                .map(|v| (v, column))
                .collect(),
        }
    }

    /// Labels of the variants this number is read from.
    pub fn variants(&self) -> Vec<&'static str> {
        match *self {
            Ours::Finished(v) => vec![v],
            _ => {
                let mut v: Vec<&'static str> = self.cells().iter().map(|c| c.0).collect();
                v.dedup();
                v
            }
        }
    }
}

/// What the paper says our number should be.
#[derive(Clone, Copy, Debug, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Expect {
    /// Equal, within the tolerance.
    Number(f64),
    /// Within [lo, hi], widened by the tolerance.
    Range(f64, f64),
    /// Greater than the bound (less the tolerance).
    Above(f64),
    /// Less than the bound (plus the tolerance).
    Below(f64),
    /// A yes/no claim: our number is 1 ([`Ours::Finished`]).
    Yes,
    /// The paper gives no number or test to compare with ("quite high"): ours is shown, the
    /// verdict is `not-comparable`.
    Unstated,
}

/// How far ours may be from the paper's value, and why that far.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Tolerance {
    /// Relative to the paper's value (of the larger end of a range, or the bound).
    pub rel: f64,
    /// Absolute, in the claim's unit.
    pub abs: f64,
    pub reason: &'static str,
}

impl Tolerance {
    /// No slack: the paper's bound or ordering as it is stated.
    pub const EXACT: Tolerance = Tolerance {
        rel: 0.0,
        abs: 0.0,
        reason: "the paper states a bound or an ordering; it is read as stated",
    };

    fn slack(&self, scale: f64) -> f64 {
        self.abs.max(self.rel * scale.abs())
    }
}

/// Our account of why a claim does not hold (shown only while it does not).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Reason {
    pub kind: ReasonKind,
    pub text: &'static str,
}

/// A one- or two-parameter sweep over unstated parameters that shows where a claim holds.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct SweepAxis {
    /// A run parameter (`plant.a`), or several tied to one value (`plant.a=plant.b`).
    pub key: &'static str,
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
    /// Why this range is the plausible one.
    pub why: &'static str,
}

/// A paper's claim and how it is tested.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Claim {
    /// Stable id, `paperN.<where>.<what>` (scripts read it).
    pub id: &'static str,
    /// Section, figure or table of the paper.
    pub source: &'static str,
    /// The paper's own words, shortened.
    pub statement: &'static str,
    /// The paper's value.
    pub paper: Expect,
    /// How the paper's value reads, with its unit ("> 40 %", "3.711 %").
    pub paper_text: &'static str,
    /// Unit of ours and of the paper's value.
    pub unit: &'static str,
    pub ours: Ours,
    pub tolerance: Tolerance,
    pub role: Role,
    /// Why it does not hold, while it does not.
    pub reason: Option<Reason>,
    /// The unstated parameters it depends on, for `sweep`.
    pub sweep: &'static [SweepAxis],
}

impl Claim {
    /// A prediction (nothing fitted to it) without a sweep, as most claims are: the papers'
    /// files build theirs from this and update the rest (`Claim { sweep: …, ..prediction(…) }`).
    #[allow(clippy::too_many_arguments)]
    pub const fn prediction(
        id: &'static str,
        source: &'static str,
        statement: &'static str,
        paper: Expect,
        paper_text: &'static str,
        unit: &'static str,
        ours: Ours,
        tolerance: Tolerance,
        reason: Option<Reason>,
    ) -> Claim {
        Claim {
            id,
            source,
            statement,
            paper,
            paper_text,
            unit,
            ours,
            tolerance,
            role: Role::Prediction,
            reason,
            sweep: &[],
        }
    }
}

/// The verdict of a claim.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    Holds,
    Fails,
    NotComparable,
}

impl Verdict {
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Fails => "fails",
            Verdict::NotComparable => "not-comparable",
        }
    }
}

/// Our number for a claim from an experiment's report: `Ok(Some(x))`, `Ok(None)` when the
/// report cannot give it (a column without a value for that run), `Err(note)` when a run it
/// reads diverged (a diverged run has no overshoot or ISE to compare).
pub fn ours(claim: &Claim, report: &Value) -> Result<Option<f64>, String> {
    let variant = |label: &str| {
        report["variants"]
            .as_array()
            .and_then(|vs| vs.iter().find(|v| v["label"] == label))
    };
    let finished = |label: &str| -> Option<Result<(), String>> {
        let v = variant(label)?;
        let s = &v["status"];
        Some(if s["finished"].as_bool() == Some(true) {
            Ok(())
        } else if s["diverged"].as_bool() == Some(true) {
            Err(format!(
                "'{label}' diverged at t = {} s",
                s["t"].as_f64().map_or("?".into(), |t| format!("{t:.3}"))
            ))
        } else {
            Err(format!("'{label}' was stopped before its end"))
        })
    };
    if let Ours::Finished(label) = claim.ours {
        return Ok(finished(label).map(|r| if r.is_ok() { 1.0 } else { 0.0 }));
    }
    let mut xs = Vec::new();
    for (label, column) in claim.ours.cells() {
        match finished(label) {
            None => return Ok(None),
            Some(Err(e)) => return Err(e),
            Some(Ok(())) => {}
        }
        match variant(label).and_then(|v| v["values"][column].as_f64()) {
            Some(x) => xs.push(x),
            None => return Ok(None),
        }
    }
    Ok(Some(match claim.ours {
        Ours::Value(_) => xs[0],
        Ours::Ratio(..) => xs[0] / xs[1],
        Ours::Difference(..) => xs[0] - xs[1],
        Ours::Rank { .. } => 1.0 + xs[1..].iter().filter(|&&o| o < xs[0]).count() as f64,
        Ours::Finished(_) => unreachable!("handled above"),
    })
    .filter(|x| x.is_finite()))
}

/// Whether `x` satisfies the paper's value within the tolerance.
pub fn satisfies(expect: Expect, tol: &Tolerance, x: f64) -> bool {
    match expect {
        Expect::Number(v) => (x - v).abs() <= tol.slack(v),
        Expect::Range(lo, hi) => {
            let s = tol.slack(hi);
            x >= lo - s && x <= hi + s
        }
        Expect::Above(b) => x > b - tol.slack(b),
        Expect::Below(b) => x < b + tol.slack(b),
        Expect::Yes => x >= 0.5,
        Expect::Unstated => false,
    }
}

/// The verdict and our number (with a note when there is none).
pub fn verdict(claim: &Claim, report: &Value) -> (Verdict, Option<f64>, Option<String>) {
    match ours(claim, report) {
        Ok(x) if matches!(claim.paper, Expect::Unstated) => (
            Verdict::NotComparable,
            x,
            Some("the paper states no value or test for this".into()),
        ),
        Err(note) if matches!(claim.paper, Expect::Unstated) => {
            (Verdict::NotComparable, None, Some(note))
        }
        Ok(Some(x)) => (
            if satisfies(claim.paper, &claim.tolerance, x) {
                Verdict::Holds
            } else {
                Verdict::Fails
            },
            Some(x),
            None,
        ),
        Ok(None) => (
            Verdict::NotComparable,
            None,
            Some("the runs give no value to compare".into()),
        ),
        // A claim about a response that our run does not have (it diverged) fails.
        Err(note) => (Verdict::Fails, None, Some(note)),
    }
}

fn paper_value_json(e: Expect, text: &str) -> Value {
    match e {
        Expect::Number(v) => json!(v),
        Expect::Range(lo, hi) => json!([lo, hi]),
        Expect::Above(_) | Expect::Below(_) | Expect::Yes | Expect::Unstated => json!(text),
    }
}

/// One claim's entry in a report: `{id, experiment, source, statement, paper_value,
/// paper_text, unit, ours, tolerance, verdict, role, [ours_note], [reason_kind, reason],
/// [sweep]}`.
pub fn to_json(exp: &Experiment, claim: &Claim, report: &Value) -> Value {
    let (v, x, note) = verdict(claim, report);
    let mut out = json!({
        "id": claim.id,
        "experiment": exp.id,
        "paper": paper_number(exp.id),
        "source": claim.source,
        "statement": claim.statement,
        "paper_value": paper_value_json(claim.paper, claim.paper_text),
        "paper_text": claim.paper_text,
        "unit": claim.unit,
        "ours": x,
        "tolerance": claim.tolerance,
        "verdict": v.as_str(),
        "role": claim.role,
    });
    if let Some(n) = note {
        out["ours_note"] = json!(n);
    }
    if v != Verdict::Holds {
        let (kind, text) = match claim.reason {
            Some(r) => (r.kind, r.text.to_string()),
            None => (
                ReasonKind::Defect,
                "no reason recorded for this verdict: the claim is new or its verdict changed"
                    .to_string(),
            ),
        };
        out["reason_kind"] = json!(kind.as_str());
        out["reason"] = json!(text);
    }
    if !claim.sweep.is_empty() {
        out["sweep"] = json!(claim.sweep);
    }
    out
}

/// Paper number of an experiment id (`paper4-models` → 4).
pub fn paper_number(experiment_id: &str) -> Option<u32> {
    experiment_id
        .strip_prefix("paper")?
        .split('-')
        .next()?
        .parse()
        .ok()
}

/// Every claim of an experiment, evaluated on its report.
pub fn evaluate(exp: &Experiment, report: &Value) -> Vec<Value> {
    exp.claims.iter().map(|c| to_json(exp, c, report)).collect()
}

/// `{holds, fails, not_comparable, by_reason_kind, predictions: {total, holds, share}}`
/// over evaluated claims.
pub fn summary(claims: &[Value]) -> Value {
    let count = |f: &dyn Fn(&Value) -> bool| claims.iter().filter(|c| f(c)).count();
    let mut by_kind = serde_json::Map::new();
    for k in ReasonKind::ALL {
        by_kind.insert(
            k.as_str().into(),
            json!(count(&|c| c["reason_kind"] == k.as_str())),
        );
    }
    let pred = |c: &Value| c["role"] == "prediction";
    let total = count(&pred);
    let held = count(&|c| pred(c) && c["verdict"] == "holds");
    json!({
        "holds": count(&|c| c["verdict"] == "holds"),
        "fails": count(&|c| c["verdict"] == "fails"),
        "not_comparable": count(&|c| c["verdict"] == "not-comparable"),
        "by_reason_kind": by_kind,
        "predictions": {
            "total": total,
            "holds": held,
            "share": if total > 0 { held as f64 / total as f64 } else { 0.0 },
        },
        "calibration_targets": count(&|c| c["role"] == "calibration"),
    })
}

/// The claims report as a table (one line per claim).
pub fn table(claims: &[Value]) -> String {
    let mark = |v: &Value| match v.as_str() {
        Some("holds") => "✔",
        Some("fails") => "✘",
        _ => "–",
    };
    let num = |v: &Value| match v.as_f64() {
        Some(x) if x != 0.0 && (x.abs() >= 1e4 || x.abs() < 1e-3) => format!("{x:.3e}"),
        Some(x) => format!("{x:.4}"),
        None => "—".into(),
    };
    let mut out = String::new();
    for c in claims {
        let unit = c["unit"].as_str().unwrap_or("");
        out.push_str(&format!(
            "{} {:<48} {:<11} paper {:<24} ours {:<12} {}{}\n",
            mark(&c["verdict"]),
            c["id"].as_str().unwrap_or(""),
            c["role"].as_str().unwrap_or(""),
            c["paper_text"].as_str().unwrap_or(""),
            format!("{} {unit}", num(&c["ours"])).trim_end(),
            c["reason_kind"].as_str().unwrap_or(""),
            c["ours_note"]
                .as_str()
                .map(|n| format!(" ({n})"))
                .unwrap_or_default(),
        ));
    }
    out.push_str(&counts(claims));
    out
}

/// "44 claims: 33 hold, 11 fail, 0 not comparable; predictions 18 of 29 hold".
fn counts(claims: &[Value]) -> String {
    let s = summary(claims);
    format!(
        "{} claims: {} hold, {} fail, {} not comparable; predictions {} of {} hold",
        claims.len(),
        s["holds"],
        s["fails"],
        s["not_comparable"],
        s["predictions"]["holds"],
        s["predictions"]["total"],
    )
}

/// The claims report as Markdown, for `docs/paperN.md` (`cargo xtask docs` writes it
/// between [`DOCS_BEGIN`] and [`DOCS_END`]; a test fails when it is out of date): a table of
/// every claim with its verdict, then why each failing one fails, then the counts.
pub fn markdown(claims: &[Value]) -> String {
    let cell = |v: &Value| {
        v.as_str()
            .unwrap_or("")
            .replace('|', "\\|")
            .replace('\n', " ")
    };
    let num = |v: &Value, unit: &str| match v.as_f64() {
        Some(x) if x != 0.0 && (x.abs() >= 1e5 || x.abs() < 1e-3) => format!("{x:.3e} {unit}"),
        Some(x) => {
            let t = format!("{x:.4}");
            let t = t.trim_end_matches('0').trim_end_matches('.');
            format!("{t} {unit}")
        }
        None => "—".into(),
    };
    let mark = |v: &Value| match v.as_str() {
        Some("holds") => "✔ holds",
        Some("fails") => "✘ fails",
        _ => "– not comparable",
    };
    let mut out = String::from(
        "| verdict | claim | source | the paper | ours | role |\n|---|---|---|---|---|---|\n",
    );
    for c in claims {
        out.push_str(&format!(
            "| {} | `{}` | {} | {} | {} | {} |\n",
            mark(&c["verdict"]),
            cell(&c["id"]),
            cell(&c["source"]),
            cell(&c["paper_text"]),
            num(&c["ours"], c["unit"].as_str().unwrap_or("")).trim_end(),
            cell(&c["role"]),
        ));
    }
    let open: Vec<&Value> = claims.iter().filter(|c| c["verdict"] != "holds").collect();
    if !open.is_empty() {
        out.push_str("\nWhy the others do not hold:\n\n");
        for c in open {
            out.push_str(&format!(
                "- `{}` ({}): {}\n",
                cell(&c["id"]),
                cell(&c["reason_kind"]),
                cell(&c["reason"]),
            ));
        }
    }
    out.push_str(&format!("\n{}.\n", counts(claims)));
    out
}

/// The line before a paper's generated claims in `docs/paperN.md`.
pub const DOCS_BEGIN: &str =
    "<!-- claims: generated by `cargo xtask docs` from `control-playground claims --paper N --format markdown`; do not edit -->";
/// The line after them. (`cargo xtask docs` writes between the two: a blank line, the
/// Markdown, the end marker.)
pub const DOCS_END: &str = "<!-- end of generated claims -->";

/// Every section, figure, table and equation each paper has, from its text (`../seeds`):
/// a claim's `source` may cite only these. Sections by number ("§5.2", "section 6.3"), figures
/// "Fig. N", tables "Table N", equations "eq. (N)".
pub const ANCHORS: &[(u32, &[&str])] = &[
    (
        1,
        &[
            "§1", "§2", "§3", "§3.1", "§3.2", "§4", "§4.1", "§4.2", "§5", "§5.1", "§5.2", "§5.3",
            "§6", "Fig. 1", "Fig. 2", "Fig. 3", "Fig. 3a", "Fig. 3b", "Fig. 4", "Fig. 5", "Fig. 6",
            "Fig. 7", "Fig. 8", "Fig. 8a", "Fig. 8b", "Fig. 9", "Table 1",
        ],
    ),
    (
        2,
        &[
            "§1", "§2", "§3", "§4", "§5", "§5.1", "§5.2", "§5.3", "§5.4", "§6", "Fig. 1", "Fig. 2",
            "Fig. 3", "Fig. 4", "Fig. 5", "Fig. 6", "Fig. 7", "Fig. 8", "Fig. 9", "Fig. 10",
            "Fig. 11", "Fig. 12", "Fig. 13", "Fig. 14", "Fig. 15", "Fig. 16", "Fig. 17", "Fig. 18",
            "Fig. 19", "Fig. 20", "Fig. 21", "Fig. 22", "Table 1", "Table 2",
        ],
    ),
    (
        3,
        &[
            "Fig. 1",
            "Fig. 2",
            "Fig. 3",
            "Fig. 4",
            "Fig. 5",
            "Fig. 6",
            "Table 1",
            "§Kinematic and Dynamic Equations of 2 DoFs SCARA Robot",
            "§MPC Controller Design",
            "§Trajectory Control Simulations",
            "§Results and Discussion",
        ],
    ),
    (
        4,
        &[
            "§2.1",
            "§3.1",
            "§3.2",
            "§3.3",
            "§3.4",
            "§3.5",
            "§4.1",
            "§4.2",
            "§4.2.1",
            "§4.2.2",
            "§4.2.3",
            "§4.2.4",
            "§4.3",
            "§4.4",
            "§5.1",
            "§5.2",
            "§5.3",
            "§5.4",
            "§6.1",
            "§6.2",
            "§6.3",
            "§6.4",
            "Fig. 4.1",
            "Fig. 4.2",
            "Fig. 4.3",
            "Fig. 4.4",
            "Fig. 4.5",
            "Fig. 4.6",
            "Fig. 4.7",
            "Fig. 4.8",
            "Fig. 5.3",
            "Fig. 6.4",
            "Fig. 6.5",
            "Fig. 6.6",
            "Fig. 6.7",
            "Table 4.1",
            "Table 4.2",
            "Table 4.3",
            "Table 4.4",
        ],
    ),
    (
        5,
        &[
            "Fig. 1",
            "Fig. 2",
            "Fig. 3",
            "Fig. 4",
            "Fig. 5",
            "Fig. 6",
            "Fig. 7",
            "Fig. 8",
            "Fig. 9",
            "Fig. 10",
            "eq. (1)",
            "eq. (2)",
            "eq. (3)",
            "eq. (4)",
            "eq. (5)",
            "eq. (6)",
            "eq. (7)",
            "§PI-control technique",
            "§Simulation results",
            "§Conclusion",
        ],
    ),
];

/// The anchors a source text cites: "Fig. N[x]", "Table N", "§N…", "eq. (N)" (several may
/// be joined: "Fig. 3 and §5.1").
pub fn cited_anchors(source: &str) -> Vec<String> {
    let mut out = Vec::new();
    let s = source;
    let mut i = 0;
    let b = s.as_bytes();
    while i < b.len() {
        let rest = &s[i..];
        let take_num = |t: &str| -> usize {
            t.char_indices()
                .take_while(|(_, c)| c.is_ascii_alphanumeric() || *c == '.')
                .map(|(k, c)| k + c.len_utf8())
                .last()
                .unwrap_or(0)
        };
        let matched = ["Fig. ", "Table ", "eq. (", "§"]
            .iter()
            .find(|p| rest.starts_with(*p));
        match matched {
            Some(p) => {
                let body = &rest[p.len()..];
                let n = if *p == "eq. (" {
                    body.find(')').map_or(0, |k| k + 1)
                } else if *p == "§" && body.starts_with(|c: char| c.is_alphabetic()) {
                    // A named section ("§Simulation results"): up to the end or a comma.
                    body.find([',', ';']).unwrap_or(body.len())
                } else {
                    take_num(body)
                };
                let anchor = format!("{p}{}", &body[..n]);
                out.push(anchor.trim_end_matches('.').to_string());
                i += p.len() + n;
            }
            None => i += rest.chars().next().map_or(1, char::len_utf8),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const CLAIM: Claim = Claim {
        id: "test.overshoot",
        source: "Fig. 3",
        statement: "overshoot above 40 %",
        paper: Expect::Above(40.0),
        paper_text: "> 40 %",
        unit: "%",
        ours: Ours::Value(("PI", "overshoot")),
        tolerance: Tolerance::EXACT,
        role: Role::Prediction,
        reason: None,
        sweep: &[],
    };

    fn report(overshoot: Option<f64>, finished: bool) -> Value {
        json!({"variants": [
            {"label": "PI", "values": {"overshoot": overshoot, "ise": 2.0},
             "status": if finished { json!({"finished": true, "diverged": false}) }
                       else { json!({"finished": false, "diverged": true, "t": 0.069, "reason": "x"}) }},
            {"label": "MPC", "values": {"overshoot": 5.0, "ise": 0.5},
             "status": {"finished": true, "diverged": false}},
        ]})
    }

    /// Mutation test: the verdict follows the runs' numbers (moving the metric across the
    /// bound flips it), a diverged run fails the claim, a missing value makes it
    /// not comparable, and an unexplained failure is reported as a defect.
    #[test]
    fn the_verdict_follows_the_metric() {
        assert_eq!(verdict(&CLAIM, &report(Some(45.0), true)).0, Verdict::Holds);
        assert_eq!(verdict(&CLAIM, &report(Some(39.9), true)).0, Verdict::Fails);
        assert_eq!(verdict(&CLAIM, &report(Some(40.0), true)).0, Verdict::Fails);
        let (v, x, note) = verdict(&CLAIM, &report(Some(45.0), false));
        assert_eq!((v, x), (Verdict::Fails, None));
        assert!(note.unwrap().contains("diverged at t = 0.069"));
        assert_eq!(
            verdict(&CLAIM, &report(None, true)).0,
            Verdict::NotComparable
        );
        let exp = crate::experiments::find("paper5-pi-vs-mpc").unwrap();
        let j = to_json(exp, &CLAIM, &report(Some(1.0), true));
        assert_eq!(j["reason_kind"], "defect");
        assert_eq!(j["ours"], json!(1.0));
        let held = to_json(exp, &CLAIM, &report(Some(41.0), true));
        assert!(held.get("reason_kind").is_none(), "{held}");
    }

    #[test]
    fn ratios_ranges_and_tolerances() {
        let ratio = Claim {
            ours: Ours::Ratio(("MPC", "ise"), ("PI", "ise")),
            paper: Expect::Above(1.0),
            ..CLAIM
        };
        // MPC's ISE 0.5 against PI's 2.0: the ratio 0.25 is not above 1.
        let (v, x, _) = verdict(&ratio, &report(Some(1.0), true));
        assert_eq!((v, x), (Verdict::Fails, Some(0.25)));
        let diff = Claim {
            ours: Ours::Difference(("PI", "ise"), ("MPC", "ise")),
            paper: Expect::Number(1.4),
            tolerance: Tolerance {
                rel: 0.1,
                abs: 0.0,
                reason: "",
            },
            ..CLAIM
        };
        assert_eq!(verdict(&diff, &report(None, true)).1, Some(1.5));
        assert_eq!(verdict(&diff, &report(None, true)).0, Verdict::Holds);
        let tight = Claim {
            tolerance: Tolerance {
                rel: 0.05,
                ..diff.tolerance
            },
            ..diff
        };
        assert_eq!(verdict(&tight, &report(None, true)).0, Verdict::Fails);
        let t = Tolerance {
            rel: 0.0,
            abs: 0.5,
            reason: "",
        };
        assert!(satisfies(Expect::Range(6.0, 6.5), &t, 6.9));
        assert!(!satisfies(Expect::Range(6.0, 6.5), &t, 7.1));
        assert!(!satisfies(Expect::Range(6.0, 6.5), &t, 5.4));
        assert!(satisfies(Expect::Below(1.0), &Tolerance::EXACT, 0.99));
        assert!(!satisfies(Expect::Below(1.0), &Tolerance::EXACT, 1.0));
        let rank = Claim {
            ours: Ours::Rank {
                column: "ise",
                variant: "PI",
                others: &["MPC"],
            },
            paper: Expect::Number(1.0),
            ..CLAIM
        };
        // PI's ISE 2.0 is behind MPC's 0.5: rank 2.
        assert_eq!(
            verdict(&rank, &report(None, true)),
            (Verdict::Fails, Some(2.0), None)
        );
        let stable = Claim {
            ours: Ours::Finished("PI"),
            paper: Expect::Yes,
            ..CLAIM
        };
        assert_eq!(verdict(&stable, &report(None, true)).0, Verdict::Holds);
        assert_eq!(verdict(&stable, &report(None, false)).0, Verdict::Fails);
    }

    #[test]
    fn sources_parse_into_anchors() {
        assert_eq!(cited_anchors("Fig. 3 and text"), vec!["Fig. 3"]);
        assert_eq!(cited_anchors("Table 4.1"), vec!["Table 4.1"]);
        assert_eq!(cited_anchors("§6.3, Fig. 6.5"), vec!["§6.3", "Fig. 6.5"]);
        assert_eq!(cited_anchors("eq. (5)"), vec!["eq. (5)"]);
        assert_eq!(
            cited_anchors("§Simulation results, Fig. 3."),
            vec!["§Simulation results", "Fig. 3"]
        );
        assert!(cited_anchors("the text").is_empty());
    }

    #[test]
    fn summary_counts_by_verdict_and_reason() {
        let exp = crate::experiments::find("paper5-pi-vs-mpc").unwrap();
        let r = report(Some(10.0), true);
        let a = to_json(exp, &CLAIM, &r);
        let b = to_json(
            exp,
            &Claim {
                paper: Expect::Below(40.0),
                ..CLAIM
            },
            &r,
        );
        let c = to_json(
            exp,
            &Claim {
                ours: Ours::Value(("PI", "none")),
                role: Role::Calibration,
                ..CLAIM
            },
            &r,
        );
        let s = summary(&[a, b, c]);
        assert_eq!(s["holds"], 1);
        assert_eq!(s["fails"], 1);
        assert_eq!(s["not_comparable"], 1);
        assert_eq!(s["by_reason_kind"]["defect"], 2);
        assert_eq!(s["predictions"]["total"], 2);
        assert_eq!(s["predictions"]["holds"], 1);
        assert_eq!(s["calibration_targets"], 1);
    }
}

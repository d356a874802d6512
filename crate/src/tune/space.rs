//! The search space of a tuning run: which parameters, in which ranges, on which scale.
//!
//! `--param KEY=LO:HI[:log]` — KEY is any numeric run parameter (`controller.kp`, `plant.i1`,
//! a bare key when unique), or one element of a vector parameter as `KEY[i]` (paper 2's
//! η = diag(η11, η22) is `controller.eta[0]` and `controller.eta[1]`). The optimisers work in
//! the unit cube: u = (x − LO)/(HI − LO), or with `log` u = (log x − log LO)/(log HI − log LO)
//! — the natural scale for weights that span decades (paper 4's Q = 6.5, R = 0.01,
//! S = 0.0005). Integer parameters (horizons) are rounded to the nearest integer.
//!
//! `--param KEY1=KEY2=LO:HI[:log]` ties several scalar parameters to one dimension (the
//! thesis's valve has a = b in eq. (3.4): `plant.a=plant.b=0.5:80:log`).
//!
//! A candidate becomes a run by appending `KEY=value` to the base configuration's overrides,
//! the value written in Rust's shortest round-trip form, so `best.set` reproduces the run
//! exactly.

use crate::config::RunConfig;
use crate::params::{ConfigError, ParamKind, ParamValue};

/// One searched dimension.
#[derive(Clone, Debug, PartialEq)]
pub struct Dim {
    /// As written (`controller.eta[1]`).
    pub name: String,
    /// The full parameter key (`controller.eta`).
    pub key: String,
    /// Element of a vector parameter.
    pub index: Option<usize>,
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
    pub integer: bool,
    /// The value in force in the base configuration (Nelder–Mead starts here).
    pub start: f64,
    /// For a vector parameter: its value in force, which the other elements keep.
    base_vector: Vec<f64>,
    /// Further parameters (full keys) set to the same value.
    pub tied: Vec<String>,
}

/// The dimensions of a tuning run, bound to its base configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Space {
    pub dims: Vec<Dim>,
}

fn num(field: &str, s: &str) -> Result<f64, ConfigError> {
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| ConfigError::new(field, format!("'{s}' is not a finite number")))
}

impl Dim {
    /// Parse `KEY=LO:HI[:log]` and check it against the base configuration.
    pub fn parse(text: &str, base: &RunConfig) -> Result<Dim, ConfigError> {
        let (name, range) = text.rsplit_once('=').ok_or_else(|| {
            ConfigError::new("--param", format!("expected KEY=LO:HI[:log], got '{text}'"))
        })?;
        let name = name.trim().to_string();
        if let Some((first, rest)) = name.split_once('=') {
            return Self::parse_tied(text, first.trim(), rest, range, base);
        }
        let field = name.as_str();
        let (key_text, index) = match name.split_once('[') {
            Some((k, rest)) => {
                let i = rest
                    .strip_suffix(']')
                    .and_then(|i| i.trim().parse::<usize>().ok())
                    .ok_or_else(|| {
                        ConfigError::new(field, "expected KEY[i] with a non-negative index i")
                    })?;
                (k.trim(), Some(i))
            }
            None => (name.as_str(), None),
        };
        let parts: Vec<&str> = range.split(':').collect();
        let (lo, hi, log) = match parts.as_slice() {
            [lo, hi] => (num(field, lo)?, num(field, hi)?, false),
            [lo, hi, s] if s.trim() == "log" => (num(field, lo)?, num(field, hi)?, true),
            [_, _, s] => {
                return Err(ConfigError::new(
                    field,
                    format!("unknown scale '{s}' (write LO:HI or LO:HI:log)"),
                ))
            }
            _ => {
                return Err(ConfigError::new(
                    field,
                    format!("expected LO:HI[:log], got '{range}'"),
                ))
            }
        };
        let (key, spec, value) = base.param(key_text)?;
        let (smin, smax, integer, vector) = match spec.kind {
            ParamKind::Real { min, max } => (min, max, false, false),
            ParamKind::Integer { min, max } => (min, max, true, false),
            ParamKind::Vector { min, max } => (min, max, false, true),
            _ => {
                return Err(ConfigError::new(
                    field,
                    "only numeric parameters can be tuned (this one is a choice or a switch)",
                ))
            }
        };
        if index.is_some() && !vector {
            return Err(ConfigError::new(
                field,
                "only a vector parameter takes an index [i]",
            ));
        }
        if !(lo < hi) {
            return Err(ConfigError::new(
                field,
                format!("LO {lo} must be below HI {hi}"),
            ));
        }
        if lo < smin || hi > smax {
            return Err(ConfigError::new(
                field,
                format!("range [{lo}, {hi}] leaves the parameter's valid range [{smin}, {smax}]"),
            ));
        }
        if log && lo <= 0.0 {
            return Err(ConfigError::new(field, "a log scale needs LO > 0"));
        }
        if integer && hi.floor() < lo.ceil() {
            return Err(ConfigError::new(
                field,
                format!("no integer lies in [{lo}, {hi}]"),
            ));
        }
        let base_vector = if vector {
            <Vec<f64> as ParamValue>::parse(&value).map_err(|m| ConfigError::new(key.clone(), m))?
        } else {
            Vec::new()
        };
        let start = match index {
            Some(i) => match base_vector.as_slice() {
                [one] => *one,
                v if i < v.len() => v[i],
                v => {
                    return Err(ConfigError::new(
                        field,
                        format!("index {i} is out of range: {key} has {} values", v.len()),
                    ))
                }
            },
            None if vector => *base_vector.first().unwrap_or(&lo),
            None => num(&key, &value)?,
        };
        Ok(Dim {
            name,
            key,
            index,
            lo,
            hi,
            log,
            integer,
            start: start.clamp(lo, hi),
            base_vector,
            tied: Vec::new(),
        })
    }

    /// `KEY1=KEY2…=LO:HI[:log]`: one dimension for several scalar parameters.
    fn parse_tied(
        text: &str,
        first: &str,
        rest: &str,
        range: &str,
        base: &RunConfig,
    ) -> Result<Dim, ConfigError> {
        let mut d = Dim::parse(&format!("{first}={range}"), base)?;
        if d.index.is_some() || !d.base_vector.is_empty() {
            return Err(ConfigError::new(
                d.name,
                "only scalar parameters can be tied to one dimension",
            ));
        }
        for k in rest.split('=').map(str::trim) {
            let other = Dim::parse(&format!("{k}={range}"), base)?;
            if other.index.is_some() || !other.base_vector.is_empty() || other.integer != d.integer
            {
                return Err(ConfigError::new(
                    k,
                    format!("cannot be tied to {}: only scalar parameters of one kind can share a dimension", d.key),
                ));
            }
            if other.key == d.key || d.tied.contains(&other.key) {
                return Err(ConfigError::new(k, format!("is tied twice in '{text}'")));
            }
            d.tied.push(other.key);
        }
        d.name = text
            .rsplit_once('=')
            .map_or(text, |(n, _)| n)
            .trim()
            .to_string();
        Ok(d)
    }

    /// Parameter value at unit coordinate u ∈ [0, 1].
    pub fn value(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        let x = if self.log {
            let (a, b) = (crate::math::log10(self.lo), crate::math::log10(self.hi));
            crate::math::exp10(a + u * (b - a))
        } else {
            self.lo + u * (self.hi - self.lo)
        };
        let x = x.clamp(self.lo, self.hi);
        if self.integer {
            x.round().clamp(self.lo.ceil(), self.hi.floor())
        } else {
            x
        }
    }

    /// Unit coordinate of a parameter value (clamped into the range).
    pub fn unit(&self, x: f64) -> f64 {
        let x = x.clamp(self.lo, self.hi);
        let u = if self.log {
            let (a, b) = (crate::math::log10(self.lo), crate::math::log10(self.hi));
            (crate::math::log10(x) - a) / (b - a)
        } else {
            (x - self.lo) / (self.hi - self.lo)
        };
        u.clamp(0.0, 1.0)
    }
}

fn fmt(x: f64) -> String {
    format!("{x}")
}

impl Space {
    pub fn parse(params: &[String], base: &RunConfig) -> Result<Space, ConfigError> {
        if params.is_empty() {
            return Err(ConfigError::new(
                "--param",
                "give at least one KEY=LO:HI to tune",
            ));
        }
        let mut dims: Vec<Dim> = Vec::new();
        for p in params {
            let d = Dim::parse(p, base)?;
            let keys = |x: &Dim| -> Vec<String> {
                std::iter::once(x.key.clone())
                    .chain(x.tied.iter().cloned())
                    .collect()
            };
            if dims.iter().any(|o| {
                keys(o).iter().any(|k| keys(&d).contains(k))
                    && (o.index == d.index || o.index.is_none() || d.index.is_none())
            }) {
                return Err(ConfigError::new(d.name, "is tuned twice"));
            }
            dims.push(d);
        }
        Ok(Space { dims })
    }

    pub fn len(&self) -> usize {
        self.dims.len()
    }

    pub fn is_empty(&self) -> bool {
        self.dims.is_empty()
    }

    /// Parameter values at a unit-cube point.
    pub fn values(&self, u: &[f64]) -> Vec<f64> {
        self.dims.iter().zip(u).map(|(d, &u)| d.value(u)).collect()
    }

    /// The overrides that set these parameter values: one assignment per key (elements of
    /// one vector parameter are written together), in the order the keys first appear.
    pub fn assignments(&self, x: &[f64]) -> Vec<(String, String)> {
        let mut out: Vec<(String, String)> = Vec::new();
        let mut vectors: Vec<(String, Vec<f64>)> = Vec::new();
        for (d, &v) in self.dims.iter().zip(x) {
            match d.index {
                None => {
                    out.push((d.key.clone(), fmt(v)));
                    out.extend(d.tied.iter().map(|k| (k.clone(), fmt(v))));
                }
                Some(i) => {
                    let slot = match vectors.iter().position(|(k, _)| *k == d.key) {
                        Some(p) => p,
                        None => {
                            out.push((d.key.clone(), String::new()));
                            vectors.push((d.key.clone(), d.base_vector.clone()));
                            vectors.len() - 1
                        }
                    };
                    let vec = &mut vectors[slot].1;
                    // One value means "all joints": expand it before setting one element.
                    if vec.len() <= i {
                        let fill = vec.first().copied().unwrap_or(v);
                        vec.resize(i + 1, fill);
                    }
                    vec[i] = v;
                }
            }
        }
        for (k, v) in vectors {
            let text = v.iter().map(|x| fmt(*x)).collect::<Vec<_>>().join(",");
            if let Some(e) = out.iter_mut().find(|(ok, _)| *ok == k) {
                e.1 = text;
            }
        }
        out
    }

    /// The run for a unit-cube point: the base configuration plus its assignments.
    pub fn config(&self, base: &RunConfig, u: &[f64]) -> RunConfig {
        let mut c = base.clone();
        c.set.extend(self.assignments(&self.values(u)));
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_scales_and_vector_elements() {
        let base = RunConfig::new("direct-drive", "pid", "step").with("controller.kp", "2,3");
        let s = Space::parse(
            &[
                "controller.kp[1]=1:100:log".into(),
                "controller.ki=0:4".into(),
            ],
            &base,
        )
        .unwrap();
        let (a, b) = (&s.dims[0], &s.dims[1]);
        assert_eq!(a.key, "controller.kp");
        assert_eq!(a.start, 3.0);
        assert!((a.value(0.5) - 10.0).abs() < 1e-12);
        assert!((a.unit(10.0) - 0.5).abs() < 1e-12);
        assert_eq!(b.value(0.25), 1.0);
        let set = s.assignments(&[7.5, 1.0]);
        assert_eq!(
            set,
            vec![
                ("controller.kp".into(), "2,7.5".into()),
                ("controller.ki".into(), "1".into())
            ]
        );
        // The candidate is a valid run whose parameters are exactly those values.
        let u = [a.unit(7.5), 0.25];
        let x = s.values(&u);
        assert!((x[0] - 7.5).abs() < 1e-12);
        let sim = s.config(&base, &u).build().unwrap();
        assert_eq!(
            sim.controller().info_json()["kp"],
            serde_json::json!([2.0, x[0]])
        );
        assert_eq!(sim.controller().info_json()["ki"], serde_json::json!([1.0]));
        // One value for all joints is expanded before an element is set.
        let one = RunConfig::new("direct-drive", "pid", "step").with("controller.kd", "4");
        let s = Space::parse(&["controller.kd[1]=0:10".into()], &one).unwrap();
        assert_eq!(s.dims[0].start, 4.0);
        assert_eq!(
            s.assignments(&[6.0]),
            vec![("controller.kd".into(), "4,6".into())]
        );
    }

    /// A tied dimension sets every key to one value: the valve's a = b of eq. (3.4).
    #[test]
    fn tied_parameters_share_a_dimension() {
        let base = RunConfig::new("soft-joint", "pid", "step");
        let s = Space::parse(&["plant.a=plant.b=0.5:80:log".into()], &base).unwrap();
        assert_eq!(s.dims[0].name, "plant.a=plant.b");
        assert_eq!(s.dims[0].tied, vec!["plant.b".to_string()]);
        assert_eq!(
            s.assignments(&[2.5]),
            vec![
                ("plant.a".into(), "2.5".into()),
                ("plant.b".into(), "2.5".into())
            ]
        );
        let u = s.dims[0].unit(2.5);
        let x = s.values(&[u])[0];
        assert!((x - 2.5).abs() < 1e-12);
        let sim = s.config(&base, &[u]).build().unwrap();
        let p = sim.plant().params_json();
        assert_eq!((p["a"].as_f64(), p["b"].as_f64()), (Some(x), Some(x)));
        for (p, field, want) in [
            ("plant.a=plant.a=1:2", "plant.a", "tied twice"),
            (
                "plant.a=controller.kp=1:2",
                "controller.kp",
                "cannot be tied",
            ),
            ("plant.a=plant.nope=1:2", "plant.nope", "unknown parameter"),
        ] {
            let e = Space::parse(&[p.into()], &base).unwrap_err();
            assert!(
                e.field.starts_with(field) && e.message.contains(want),
                "{p}: {e}"
            );
        }
        let e =
            Space::parse(&["plant.a=plant.b=1:2".into(), "plant.b=1:3".into()], &base).unwrap_err();
        assert!(e.message.contains("tuned twice"), "{e}");
    }

    #[test]
    fn integer_parameters_round_and_bad_ranges_name_the_field() {
        let base = RunConfig::new("soft-joint", "mpc-linear", "step");
        let d = Dim::parse("controller.horizon=5:30", &base).unwrap();
        assert!(d.integer);
        assert_eq!(d.value(0.51), 18.0);
        for (p, field, want) in [
            ("controller.kp=1:2", "controller.kp", "unknown parameter"),
            (
                "controller.horizon=0:30",
                "controller.horizon",
                "valid range",
            ),
            ("controller.q=2:1", "controller.q", "below"),
            ("controller.q=0:1:log", "controller.q", "LO > 0"),
            ("controller.q=1:2:lin", "controller.q", "unknown scale"),
            ("controller.q=a:2", "controller.q", "not a finite number"),
            ("controller.solver=1:2", "controller.solver", "only numeric"),
            ("controller.q[0]=1:2", "controller.q", "only a vector"),
            ("controller.q", "--param", "KEY=LO:HI"),
        ] {
            let e = Dim::parse(p, &base).unwrap_err();
            assert!(e.field.starts_with(field), "{p}: {e}");
            assert!(e.message.contains(want), "{p}: {e}");
        }
    }
}

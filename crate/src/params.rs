//! Parameter structs as plain data with their schema.
//!
//! Every tunable value in the crate (plant, controller, scenario, simulation settings) lives in
//! a struct declared with [`params!`]. The macro keeps each value's default, unit, valid range
//! and documentation beside the field, and derives from that one declaration: `Default`, serde,
//! string parsing for `--set key=value` and URL overrides, range validation with errors that
//! name the field, and the [`ParamSpec`] list that the CLI's `list` and the page's forms read.

use serde::Serialize;
use serde_json::Value;
use std::fmt;

/// An invalid configuration value; `field` is the full dotted key (e.g. `plant.i1`).
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError {
    pub field: String,
    pub message: String,
}

impl ConfigError {
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}

impl std::error::Error for ConfigError {}

/// What kind of value a parameter holds, with its bounds (inclusive).
#[derive(Clone, Debug, Serialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum ParamKind {
    Real {
        min: f64,
        max: f64,
    },
    Integer {
        min: f64,
        max: f64,
    },
    Bool,
    /// A list of reals; every element lies in [min, max].
    Vector {
        min: f64,
        max: f64,
    },
    Choice {
        options: Vec<&'static str>,
    },
}

/// Description of one parameter, produced from its declaration.
#[derive(Clone, Debug, Serialize)]
pub struct ParamSpec {
    pub key: &'static str,
    #[serde(flatten)]
    pub kind: ParamKind,
    pub default: Value,
    pub unit: &'static str,
    pub doc: String,
}

/// A type a parameter may have.
pub trait ParamValue: Sized + Clone {
    fn parse(s: &str) -> Result<Self, String>;
    fn check(&self, min: f64, max: f64) -> Result<(), String>;
    fn to_json(&self) -> Value;
    fn kind(min: f64, max: f64) -> ParamKind;
}

fn check_real(v: f64, min: f64, max: f64) -> Result<(), String> {
    if !v.is_finite() {
        return Err(format!("must be a finite number, got {v}"));
    }
    if v < min || v > max {
        return Err(format!("{v} is outside the valid range [{min}, {max}]"));
    }
    Ok(())
}

impl ParamValue for f64 {
    fn parse(s: &str) -> Result<Self, String> {
        s.trim()
            .parse::<f64>()
            .map_err(|_| format!("expected a number, got '{s}'"))
    }
    fn check(&self, min: f64, max: f64) -> Result<(), String> {
        check_real(*self, min, max)
    }
    fn to_json(&self) -> Value {
        serde_json::json!(self)
    }
    fn kind(min: f64, max: f64) -> ParamKind {
        ParamKind::Real { min, max }
    }
}

macro_rules! integer_param {
    ($t:ty) => {
        impl ParamValue for $t {
            fn parse(s: &str) -> Result<Self, String> {
                let t = s.trim();
                // Accept "20" and "20.0" (JSON numbers from the page), reject "2.5" and "-1".
                if let Ok(v) = t.parse::<$t>() {
                    return Ok(v);
                }
                match t.parse::<f64>() {
                    Ok(f)
                        if f.is_finite()
                            && f >= 0.0
                            && f.fract() == 0.0
                            && f <= <$t>::MAX as f64 =>
                    {
                        Ok(f as $t)
                    }
                    _ => Err(format!("expected a non-negative integer, got '{s}'")),
                }
            }
            fn check(&self, min: f64, max: f64) -> Result<(), String> {
                check_real(*self as f64, min, max)
            }
            fn to_json(&self) -> Value {
                serde_json::json!(self)
            }
            fn kind(min: f64, max: f64) -> ParamKind {
                ParamKind::Integer { min, max }
            }
        }
    };
}
integer_param!(usize);
integer_param!(u64);

impl ParamValue for bool {
    fn parse(s: &str) -> Result<Self, String> {
        match s.trim() {
            "true" | "1" | "yes" | "on" => Ok(true),
            "false" | "0" | "no" | "off" => Ok(false),
            _ => Err(format!("expected true or false, got '{s}'")),
        }
    }
    fn check(&self, _: f64, _: f64) -> Result<(), String> {
        Ok(())
    }
    fn to_json(&self) -> Value {
        serde_json::json!(self)
    }
    fn kind(_: f64, _: f64) -> ParamKind {
        ParamKind::Bool
    }
}

impl ParamValue for Vec<f64> {
    /// Comma-separated reals, optionally in brackets: `1,2.5` or `[1, 2.5]`.
    fn parse(s: &str) -> Result<Self, String> {
        let t = s.trim().trim_start_matches('[').trim_end_matches(']');
        if t.trim().is_empty() {
            return Ok(Vec::new());
        }
        t.split(',')
            .map(|p| {
                p.trim()
                    .parse::<f64>()
                    .map_err(|_| format!("expected comma-separated numbers, got '{s}'"))
            })
            .collect()
    }
    fn check(&self, min: f64, max: f64) -> Result<(), String> {
        for (i, v) in self.iter().enumerate() {
            check_real(*v, min, max).map_err(|e| format!("element {i}: {e}"))?;
        }
        Ok(())
    }
    fn to_json(&self) -> Value {
        serde_json::json!(self)
    }
    fn kind(min: f64, max: f64) -> ParamKind {
        ParamKind::Vector { min, max }
    }
}

/// Declares an enum usable as a parameter: parsed from and shown as its kebab-case names.
#[macro_export]
macro_rules! choice {
    ($(#[doc = $sdoc:literal])* pub enum $name:ident { $($(#[doc = $doc:literal])* $var:ident = $s:literal),+ $(,)? }) => {
        $(#[doc = $sdoc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
        pub enum $name { $($(#[doc = $doc])* #[serde(rename = $s)] $var),+ }
        impl $name {
            pub const OPTIONS: &'static [&'static str] = &[$($s),+];
            pub fn as_str(&self) -> &'static str { match self { $(Self::$var => $s),+ } }
        }
        impl $crate::params::ParamValue for $name {
            fn parse(s: &str) -> Result<Self, String> {
                match s.trim().trim_matches('"') {
                    $($s => Ok(Self::$var),)+
                    _ => Err(format!("expected one of {}, got '{}'", Self::OPTIONS.join(", "), s)),
                }
            }
            fn check(&self, _: f64, _: f64) -> Result<(), String> { Ok(()) }
            fn to_json(&self) -> serde_json::Value { serde_json::Value::String(self.as_str().into()) }
            fn kind(_: f64, _: f64) -> $crate::params::ParamKind {
                $crate::params::ParamKind::Choice { options: Self::OPTIONS.to_vec() }
            }
        }
    };
}

/// A parameter struct: schema, parsing and validation derived from its declaration.
pub trait Params: Default + Clone + fmt::Debug {
    fn specs() -> Vec<ParamSpec>;
    /// Set one field from its string form; `Err` carries the message (the caller adds the key).
    fn set(&mut self, key: &str, value: &str) -> Result<(), String>;
    fn has(key: &str) -> bool;
    /// Check every field against its range; the error names `prefix.field`.
    fn validate_fields(&self, prefix: &str) -> Result<(), ConfigError>;
    fn to_json(&self) -> serde_json::Map<String, Value>;

    /// Defaults, then `overrides` in order, then validation.
    fn from_overrides(prefix: &str, overrides: &[(String, String)]) -> Result<Self, ConfigError> {
        let mut p = Self::default();
        p.apply(prefix, overrides)?;
        Ok(p)
    }

    fn apply(&mut self, prefix: &str, overrides: &[(String, String)]) -> Result<(), ConfigError> {
        for (k, v) in overrides {
            if !Self::has(k) {
                return Err(ConfigError::new(
                    format!("{prefix}.{k}"),
                    "unknown parameter",
                ));
            }
            self.set(k, v)
                .map_err(|m| ConfigError::new(format!("{prefix}.{k}"), m))?;
        }
        self.validate_fields(prefix)
    }
}

/// Declare a parameter struct. Each field: doc comments, `name: Type = default, "unit", [min, max];`.
#[macro_export]
macro_rules! params {
    (
        $(#[doc = $sdoc:literal])*
        pub struct $name:ident {
            $( $(#[doc = $doc:literal])* $field:ident : $ty:ty = $default:expr, $unit:literal, [$min:expr, $max:expr] ; )*
        }
    ) => {
        $(#[doc = $sdoc])*
        #[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(default, deny_unknown_fields)]
        pub struct $name { $( $(#[doc = $doc])* pub $field: $ty, )* }

        impl Default for $name {
            fn default() -> Self { Self { $($field: $default,)* } }
        }

        impl $crate::params::Params for $name {
            fn specs() -> Vec<$crate::params::ParamSpec> {
                let d = Self::default();
                vec![$($crate::params::ParamSpec {
                    key: stringify!($field),
                    kind: <$ty as $crate::params::ParamValue>::kind($min as f64, $max as f64),
                    default: $crate::params::ParamValue::to_json(&d.$field),
                    unit: $unit,
                    doc: [$($doc.trim()),*].join(" "),
                }),*]
            }
            fn set(&mut self, key: &str, value: &str) -> Result<(), String> {
                match key {
                    $(stringify!($field) => { self.$field = <$ty as $crate::params::ParamValue>::parse(value)?; Ok(()) })*
                    _ => Err("unknown parameter".into()),
                }
            }
            fn has(key: &str) -> bool { matches!(key, $(stringify!($field))|*) }
            #[allow(unused_variables)]
            fn validate_fields(&self, prefix: &str) -> Result<(), $crate::params::ConfigError> {
                $(
                    <$ty as $crate::params::ParamValue>::check(&self.$field, $min as f64, $max as f64)
                        .map_err(|m| $crate::params::ConfigError::new(format!("{}.{}", prefix, stringify!($field)), m))?;
                )*
                Ok(())
            }
            fn to_json(&self) -> serde_json::Map<String, serde_json::Value> {
                #[allow(unused_mut)]
                let mut m = serde_json::Map::new();
                $( m.insert(stringify!($field).into(), $crate::params::ParamValue::to_json(&self.$field)); )*
                m
            }
        }
    };
}

/// Check that a vector-valued field has the length the plant needs.
pub fn check_len(field: &str, v: &[f64], n: usize) -> Result<(), ConfigError> {
    if v.len() != n {
        return Err(ConfigError::new(
            field,
            format!("expected {n} values, got {}", v.len()),
        ));
    }
    Ok(())
}

/// Expand a vector with one value per `item` (one value = all).
pub(crate) fn per_item(
    field: &str,
    v: &[f64],
    n: usize,
    item: &str,
) -> Result<Vec<f64>, ConfigError> {
    match v.len() {
        1 => Ok(vec![v[0]; n]),
        k if k == n => Ok(v.to_vec()),
        k => Err(ConfigError::new(
            field,
            if n == 1 {
                format!("expected 1 value (one {item}), got {k}")
            } else {
                format!("expected 1 or {n} values (one per {item}), got {k}")
            },
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    crate::params! {
        /// Test struct.
        pub struct Demo {
            /// A gain.
            k: f64 = 1.5, "N/m", [0.0, 10.0];
            /// A count.
            n: usize = 3, "", [1, 100];
            /// Weights.
            w: Vec<f64> = vec![1.0, 2.0], "", [0.0, 1e6];
        }
    }

    #[test]
    fn per_item_broadcasts_one_value_and_says_how_many_it_wants() {
        assert_eq!(per_item("f", &[2.0], 3, "joint").unwrap(), vec![2.0; 3]);
        assert_eq!(
            per_item("f", &[1.0, 2.0], 2, "joint").unwrap(),
            vec![1.0, 2.0]
        );
        let e = per_item("controller.q", &[1.0, 2.0], 3, "output").unwrap_err();
        assert_eq!(e.field, "controller.q");
        assert_eq!(e.message, "expected 1 or 3 values (one per output), got 2");
        // One item: not "expected 1 or 1 values".
        let e = per_item("controller.q", &[1.0, 2.0], 1, "output").unwrap_err();
        assert_eq!(e.message, "expected 1 value (one output), got 2");
    }

    #[test]
    fn parse_validate_and_name_the_field() {
        let ok = Demo::from_overrides(
            "x",
            &[("k".into(), "2".into()), ("w".into(), "[3, 4]".into())],
        )
        .unwrap();
        assert_eq!(ok.k, 2.0);
        assert_eq!(ok.w, vec![3.0, 4.0]);
        let e = Demo::from_overrides("x", &[("k".into(), "-1".into())]).unwrap_err();
        assert_eq!(e.field, "x.k");
        let e = Demo::from_overrides("x", &[("k".into(), "NaN".into())]).unwrap_err();
        assert!(e.message.contains("finite"), "{e}");
        let e = Demo::from_overrides("x", &[("n".into(), "0".into())]).unwrap_err();
        assert_eq!(e.field, "x.n");
        let e = Demo::from_overrides("x", &[("zz".into(), "1".into())]).unwrap_err();
        assert_eq!(e.to_string(), "x.zz: unknown parameter");
        let specs = Demo::specs();
        assert_eq!(specs[0].doc, "A gain.");
        assert_eq!(specs[1].default, serde_json::json!(3));
    }
}

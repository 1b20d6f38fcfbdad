//! One definition per parameter: [`params!`](crate::params) declares a section's fields once —
//! type, default, range, label, unit, hint — and generates from it the validated struct with its
//! `Default`, the as-written struct (every field optional, unknown keys refused), the field-wise
//! override, the validation, and the schema that the page builds its parameter panel from.

use crate::geometry::Quat;
use crate::json::SpecError;
#[allow(unused_imports)]
use crate::prelude::*;
use nalgebra::Vector3;
use serde::Serialize;
use serde::de::{Deserialize, DeserializeOwned, Deserializer};
use serde_json::Value;

/// The allowed values of a number: `min ≤ v ≤ max` (or `<` where exclusive); `None`: no bound.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Range {
    /// Lower bound.
    pub min: Option<f64>,
    /// Upper bound.
    pub max: Option<f64>,
    /// Whether `min` itself is excluded.
    pub min_exclusive: bool,
    /// Whether `max` itself is excluded.
    pub max_exclusive: bool,
}

impl Range {
    /// Any finite value.
    pub const ANY: Range = Range { min: None, max: None, min_exclusive: false, max_exclusive: false };
    /// `v > 0`.
    pub const POSITIVE: Range = Range { min: Some(0.0), max: None, min_exclusive: true, max_exclusive: false };
    /// `v ≥ 0`.
    pub const NON_NEGATIVE: Range = Range { min: Some(0.0), max: None, min_exclusive: false, max_exclusive: false };
    /// `0 ≤ v ≤ 1`.
    pub const UNIT: Range = Range::between(0.0, 1.0);
    /// `0 < v < 1`.
    pub const OPEN_UNIT: Range = Range { min: Some(0.0), max: Some(1.0), min_exclusive: true, max_exclusive: true };

    /// `min ≤ v ≤ max`.
    pub const fn between(min: f64, max: f64) -> Range {
        Range { min: Some(min), max: Some(max), min_exclusive: false, max_exclusive: false }
    }

    /// `v ≥ min`.
    pub const fn at_least(min: f64) -> Range {
        Range { min: Some(min), max: None, min_exclusive: false, max_exclusive: false }
    }

    /// Whether `v` is finite and inside.
    pub fn contains(&self, v: f64) -> bool {
        let above = self.min.is_none_or(|m| if self.min_exclusive { v > m } else { v >= m });
        let below = self.max.is_none_or(|m| if self.max_exclusive { v < m } else { v <= m });
        v.is_finite() && above && below
    }

    /// `Ok(v)` if inside, else an error at `key` that says the range.
    pub fn check(&self, key: &str, v: f64) -> Result<f64, SpecError> {
        if self.contains(v) {
            return Ok(v);
        }
        let what = match (self.min, self.max) {
            (Some(m), None) if m == 0.0 && self.min_exclusive => "must be a positive number".to_string(),
            (Some(0.0), None) => "must be a number ≥ 0".to_string(),
            (Some(m), None) => format!("must be at least {m}"),
            (None, Some(m)) => format!("must be at most {m}"),
            (Some(a), Some(b)) => format!("must be between {a} and {b}"),
            (None, None) => "must be a finite number".to_string(),
        };
        Err(SpecError::new(key, format!("{what}, found {v}")))
    }
}

/// A parameter's type: what it is written as in JSON (`Raw`), how it is checked, how its value
/// is shown in the schema.
pub trait Param: Clone {
    /// Its JSON form.
    type Raw: DeserializeOwned + Clone + PartialEq + core::fmt::Debug;
    /// The schema's kind: `number`, `int`, `bool`, `vec3`, `quat`, `choice` or `section`.
    const KIND: &'static str;
    /// Whether `null` is a value of it.
    const NULLABLE: bool = false;
    /// The checked value of `raw`, or an error at `key`.
    fn build(key: &str, raw: Self::Raw, range: &Range) -> Result<Self, SpecError>;
    /// The value as JSON, for the schema's defaults.
    fn to_json(&self) -> Value;
    /// The fields of a section.
    fn fields() -> Option<Vec<FieldSchema>> {
        None
    }
    /// The values a `choice` may take, as written.
    fn choices() -> Option<&'static [&'static str]> {
        None
    }
}

impl Param for f64 {
    type Raw = f64;
    const KIND: &'static str = "number";
    fn build(key: &str, raw: f64, range: &Range) -> Result<f64, SpecError> {
        range.check(key, raw)
    }
    fn to_json(&self) -> Value {
        Value::from(*self)
    }
}

macro_rules! integer_param {
    ($($t:ty),*) => {$(
        impl Param for $t {
            type Raw = $t;
            const KIND: &'static str = "int";
            fn build(key: &str, raw: $t, range: &Range) -> Result<$t, SpecError> {
                range.check(key, raw as f64).map(|_| raw)
            }
            fn to_json(&self) -> Value {
                Value::from(*self)
            }
        }
    )*};
}
integer_param!(u32, u64, usize);

impl Param for bool {
    type Raw = bool;
    const KIND: &'static str = "bool";
    fn build(_: &str, raw: bool, _: &Range) -> Result<bool, SpecError> {
        Ok(raw)
    }
    fn to_json(&self) -> Value {
        Value::from(*self)
    }
}

impl Param for Vector3<f64> {
    type Raw = [f64; 3];
    const KIND: &'static str = "vec3";
    fn build(key: &str, raw: [f64; 3], _: &Range) -> Result<Self, SpecError> {
        crate::json::vector3(key, raw)
    }
    fn to_json(&self) -> Value {
        Value::from(self.as_slice().to_vec())
    }
}

impl Param for Quat {
    type Raw = [f64; 4];
    const KIND: &'static str = "quat";
    fn build(key: &str, raw: [f64; 4], _: &Range) -> Result<Self, SpecError> {
        if raw.iter().any(|x| !x.is_finite()) {
            return Err(SpecError::new(key, "has a non-finite component"));
        }
        let q = Quat::from_array(raw);
        if (q.norm() - 1.0).abs() > 1e-3 {
            return Err(SpecError::new(
                key,
                format!("has norm {}, but must be a unit quaternion [w, x, y, z]", q.norm()),
            ));
        }
        Ok(q.normalized().expect("norm is near 1"))
    }
    fn to_json(&self) -> Value {
        Value::from(self.to_array().to_vec())
    }
}

/// A parameter that may be `null` (no gate, no cap, off).
impl<T: Param> Param for Option<T> {
    type Raw = Option<T::Raw>;
    const KIND: &'static str = T::KIND;
    const NULLABLE: bool = true;
    fn build(key: &str, raw: Option<T::Raw>, range: &Range) -> Result<Self, SpecError> {
        raw.map(|r| T::build(key, r, range)).transpose()
    }
    fn to_json(&self) -> Value {
        self.as_ref().map_or(Value::Null, T::to_json)
    }
    fn fields() -> Option<Vec<FieldSchema>> {
        T::fields()
    }
    fn choices() -> Option<&'static [&'static str]> {
        T::choices()
    }
}

/// One parameter as the page shows it (camelCase for JS).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct FieldSchema {
    /// The JSON key.
    pub key: &'static str,
    /// A short label.
    pub label: &'static str,
    /// Its unit (empty for none).
    pub unit: &'static str,
    /// One sentence of what it does.
    pub hint: &'static str,
    /// [`Param::KIND`].
    pub kind: &'static str,
    /// For a parameter that may be `null`: what `null` means ("no gate").
    pub nullable: Option<&'static str>,
    /// Whether its type admits `null` ([`Param::NULLABLE`]): then `nullable` must say what it means.
    #[serde(skip)]
    pub admits_null: bool,
    /// The default, as JSON.
    pub default: Value,
    /// The value a `null`-default field offers when switched on.
    pub suggest: Option<Value>,
    /// The allowed values.
    #[serde(flatten)]
    pub range: Range,
    /// Shown first, before "Advanced".
    pub basic: bool,
    /// A section's own fields.
    pub fields: Option<Vec<FieldSchema>>,
    /// The values of a `choice`, as written.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub choices: Option<&'static [&'static str]>,
}

/// Deserialises a present key (absent keys are `None` through `#[serde(default)]`).
pub fn present<'de, T: Deserialize<'de>, D: Deserializer<'de>>(d: D) -> Result<Option<T>, D::Error> {
    T::deserialize(d).map(Some)
}

/// Declares a section of parameters once; see the module's documentation and
/// [`crate::spec::filter`] for its use.
#[macro_export]
#[doc(hidden)]
macro_rules! params {
    (@opt) => { None };
    (@opt $v:expr) => { Some($v) };
    (
        $(#[$cmeta:meta])* config $config:ident;
        $(#[$smeta:meta])* spec $spec:ident;
        fields {$(
            $(#[doc = $doc:literal])*
            $field:ident : $ty:ty = $default:expr ;
                range $range:expr , label $label:literal , unit $unit:literal , basic $basic:literal ,
                $(null $null:literal ,)? $(suggest $suggest:expr ,)?
                hint $hint:literal ;
        )*}
    ) => {
        $(#[$cmeta])*
        #[derive(Clone, Debug, PartialEq)]
        pub struct $config {$(
            $(#[doc = $doc])*
            pub $field: $ty,
        )*}

        impl Default for $config {
            fn default() -> Self {
                $config { $($field: $default,)* }
            }
        }

        impl $config {
            /// The section as a file would write it, every field given (`null` where off).
            pub fn to_section(&self) -> serde_json::Value {
                let mut m = serde_json::Map::new();
                $(m.insert(
                    stringify!($field).to_string(),
                    <$ty as $crate::spec::param::Param>::to_json(&self.$field),
                );)*
                serde_json::Value::Object(m)
            }
        }

        $(#[$smeta])*
        #[derive(Clone, Debug, Default, serde::Deserialize, PartialEq)]
        #[serde(deny_unknown_fields)]
        pub struct $spec {$(
            #[doc = concat!("See [`", stringify!($config), "::", stringify!($field), "`].")]
            #[serde(default, deserialize_with = "crate::spec::param::present")]
            pub $field: Option<<$ty as $crate::spec::param::Param>::Raw>,
        )*}

        impl $spec {
            /// This spec with every field that `other` sets replaced by `other`'s.
            pub fn overridden_by(&self, other: &$spec) -> $spec {
                $spec { $($field: other.$field.clone().or_else(|| self.$field.clone()),)* }
            }

            /// The validated values: each field given is checked (errors name `{prefix}{field}`),
            /// each absent one is taken from `defaults`.
            pub fn build_over(&self, defaults: &$config, prefix: &str) -> Result<$config, $crate::json::SpecError> {
                Ok($config {$(
                    $field: match &self.$field {
                        None => defaults.$field.clone(),
                        Some(raw) => <$ty as $crate::spec::param::Param>::build(
                            &format!("{prefix}{}", stringify!($field)),
                            raw.clone(),
                            &$range,
                        )?,
                    },
                )*})
            }

            /// Every field's key, label, unit, hint, kind, default and range, in order.
            pub fn schema() -> Vec<$crate::spec::param::FieldSchema> {
                let d = $config::default();
                vec![$(
                    $crate::spec::param::FieldSchema {
                        key: stringify!($field),
                        label: $label,
                        unit: $unit,
                        hint: $hint,
                        kind: <$ty as $crate::spec::param::Param>::KIND,
                        nullable: $crate::params!(@opt $($null)?),
                        admits_null: <$ty as $crate::spec::param::Param>::NULLABLE,
                        default: <$ty as $crate::spec::param::Param>::to_json(&d.$field),
                        suggest: $crate::params!(@opt $(serde_json::Value::from($suggest))?),
                        range: $range,
                        basic: $basic,
                        fields: <$ty as $crate::spec::param::Param>::fields(),
                        choices: <$ty as $crate::spec::param::Param>::choices(),
                    },
                )*]
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_check_and_say_their_bounds() {
        assert!(Range::POSITIVE.contains(1e-300) && !Range::POSITIVE.contains(0.0));
        assert!(Range::NON_NEGATIVE.contains(0.0) && !Range::NON_NEGATIVE.contains(-1e-300));
        assert!(!Range::ANY.contains(f64::NAN) && !Range::ANY.contains(f64::INFINITY));
        assert!(!Range::OPEN_UNIT.contains(1.0) && Range::UNIT.contains(1.0));
        assert_eq!(
            Range::POSITIVE.check("a.b", -1.0).unwrap_err().to_string(),
            "a.b: must be a positive number, found -1"
        );
        assert_eq!(
            Range::between(1.0, 50.0).check("k", 60.0).unwrap_err().message,
            "must be between 1 and 50, found 60"
        );
    }

    #[test]
    fn a_quaternion_must_be_unit() {
        assert!(Quat::build("q", [2.0, 0.0, 0.0, 0.0], &Range::ANY).is_err());
        assert!(Quat::build("q", [f64::NAN, 0.0, 0.0, 0.0], &Range::ANY).is_err());
        assert_eq!(Quat::build("q", [1.0, 0.0, 0.0, 0.0], &Range::ANY).unwrap(), Quat::IDENTITY);
    }
}

//! Strict reading of a study's JSON, where serde alone is lenient:
//! - [`read_value`]: the text as a `serde_json::Value`, refusing a key that appears twice in
//!   one object (`serde_json` would keep the last silently), the error naming its path;
//! - [`tagged_enum!`]: `Deserialize` of the `{"kind": …, fields}` enums without serde's
//!   internally tagged representation, which buffers the object (so a type error names the
//!   object, not the field) and lets unit variants accept any key (`{kind: s1002, points_mm}`).
//!   The tag is read first, the rest deserialized as that variant's fields with
//!   `deny_unknown_fields`, and a field error carries the field's path inside the object
//!   ([`split_inner_path`] joins it to the object's path).

use serde::de::{self, DeserializeSeed, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Value};
use std::fmt;

/// Marks a path inside a tagged object at the start of an error message.
const INNER: char = '\u{1f}';

/// The JSON text as a value; a duplicate key is an error with the path of that key.
pub fn read_value(json: &str) -> Result<Value, (String, String)> {
    let mut deserializer = serde_json::Deserializer::from_str(json);
    let value = serde_path_to_error::deserialize::<_, StrictValue>(&mut deserializer);
    match value {
        Ok(StrictValue(value)) => match deserializer.end() {
            Ok(()) => Ok(value),
            Err(error) => Err((String::new(), format!("not valid JSON: {error}"))),
        },
        Err(error) => {
            let path = error.path().to_string();
            let inner = error.into_inner();
            let message = inner.to_string();
            if let Some(rest) = message.strip_prefix(DUPLICATE) {
                let (key, message) = rest.split_once(INNER).unwrap_or((rest, ""));
                let path = if path == "." { key.to_string() } else { format!("{path}.{key}") };
                return Err((path, message.to_string()));
            }
            if inner.is_syntax() || inner.is_eof() || inner.is_io() {
                return Err((String::new(), format!("not valid JSON: {message}")));
            }
            Err((if path == "." { String::new() } else { path }, message))
        }
    }
}

const DUPLICATE: &str = "\u{1e}duplicate";

struct StrictValue(Value);

impl<'de> de::Deserialize<'de> for StrictValue {
    fn deserialize<D: de::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(StrictVisitor)
    }
}

struct StrictVisitor;

impl<'de> Visitor<'de> for StrictVisitor {
    type Value = StrictValue;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> Result<StrictValue, E> {
        Ok(StrictValue(Value::Bool(v)))
    }
    fn visit_i64<E>(self, v: i64) -> Result<StrictValue, E> {
        Ok(StrictValue(Value::from(v)))
    }
    fn visit_u64<E>(self, v: u64) -> Result<StrictValue, E> {
        Ok(StrictValue(Value::from(v)))
    }
    fn visit_f64<E>(self, v: f64) -> Result<StrictValue, E> {
        Ok(StrictValue(serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number)))
    }
    fn visit_str<E>(self, v: &str) -> Result<StrictValue, E> {
        Ok(StrictValue(Value::String(v.to_string())))
    }
    fn visit_string<E>(self, v: String) -> Result<StrictValue, E> {
        Ok(StrictValue(Value::String(v)))
    }
    fn visit_unit<E>(self) -> Result<StrictValue, E> {
        Ok(StrictValue(Value::Null))
    }
    fn visit_none<E>(self) -> Result<StrictValue, E> {
        Ok(StrictValue(Value::Null))
    }
    fn visit_some<D: de::Deserializer<'de>>(self, d: D) -> Result<StrictValue, D::Error> {
        de::Deserialize::deserialize(d)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<StrictValue, A::Error> {
        let mut items = Vec::new();
        while let Some(StrictValue(item)) = seq.next_element()? {
            items.push(item);
        }
        Ok(StrictValue(Value::Array(items)))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<StrictValue, A::Error> {
        let mut out = Map::new();
        while let Some(key) = map.next_key::<String>()? {
            if out.contains_key(&key) {
                return Err(de::Error::custom(format!(
                    "{DUPLICATE}{key}{INNER}duplicate key \"{}\" (a key may appear once in an object)",
                    key.escape_debug()
                )));
            }
            let StrictValue(value) = map.next_value_seed(ValueSeed)?;
            out.insert(key, value);
        }
        Ok(StrictValue(Value::Object(out)))
    }
}

struct ValueSeed;

impl<'de> DeserializeSeed<'de> for ValueSeed {
    type Value = StrictValue;
    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<StrictValue, D::Error> {
        de::Deserialize::deserialize(d)
    }
}

/// Reads a `{"kind": …, fields}` object as the externally tagged `Repr` (`{kind: {fields}}`),
/// so serde checks the variant's fields with their paths; a field error's message starts with
/// the field's path inside the object (see [`split_inner_path`]).
pub fn tagged<'de, D, Repr>(deserializer: D, kinds: &[&str]) -> Result<Repr, D::Error>
where
    D: de::Deserializer<'de>,
    Repr: de::DeserializeOwned,
{
    let mut map = Map::<String, Value>::deserialize(deserializer)?;
    let kind = match map.remove("kind") {
        Some(Value::String(kind)) => kind,
        Some(other) => {
            return Err(de::Error::custom(format!(
                "{INNER}kind{INNER}must be a string, one of {} (got {other})",
                kinds.join(", ")
            )))
        }
        None => {
            return Err(de::Error::custom(format!(
                "missing field `kind` (one of {})",
                kinds.join(", ")
            )))
        }
    };
    if !kinds.contains(&kind.as_str()) {
        return Err(de::Error::custom(format!(
            "{INNER}kind{INNER}unknown kind \"{}\", expected one of {}",
            kind.escape_debug(),
            kinds.join(", ")
        )));
    }
    let mut outer = Map::new();
    outer.insert(kind, Value::Object(map));
    serde_path_to_error::deserialize::<_, Repr>(Value::Object(outer)).map_err(|error| {
        let inner: Vec<String> = error
            .path()
            .iter()
            .filter_map(|segment| match segment {
                serde_path_to_error::Segment::Enum { .. } => None,
                other => Some(other.to_string()),
            })
            .collect();
        let mut path = String::new();
        for segment in inner {
            if !path.is_empty() && !segment.starts_with('[') {
                path.push('.');
            }
            path.push_str(&segment);
        }
        de::Error::custom(format!("{INNER}{path}{INNER}{}", error.into_inner()))
    })
}

use serde::Deserialize;

/// Splits a message of [`tagged`] into the path inside the object and the message; joins it to
/// the object's `path`.
pub fn split_inner_path(path: String, message: String) -> (String, String) {
    let Some(rest) = message.strip_prefix(INNER) else {
        return (path, message);
    };
    let Some((inner, message)) = rest.split_once(INNER) else {
        return (path, rest.to_string());
    };
    let joined = match (path.is_empty(), inner.is_empty()) {
        (_, true) => path,
        (true, false) => inner.to_string(),
        (false, false) if inner.starts_with('[') => format!("{path}{inner}"),
        (false, false) => format!("{path}.{inner}"),
    };
    (joined, message.to_string())
}

/// `Deserialize` for a `{"kind": …}` enum through [`tagged`]: `tagged_enum!(Enum, Repr,
/// [serde attributes of Repr], { Variant (#[serde(rename = "…")])? { field: Type, … }, … })`
/// declares `Repr` (externally tagged, every variant a struct variant that denies unknown
/// fields) and converts it. The kinds listed are the JSON names.
#[macro_export]
#[doc(hidden)]
macro_rules! tagged_enum {
    ($ty:ident, $repr:ident, [$($attr:meta),*], [$($kind:literal),*], {
        $( $(#[$vattr:meta])* $variant:ident { $($field:ident : $fty:ty),* } $(=> $unit:tt)? ),* $(,)?
    }) => {
        #[derive(serde::Deserialize)]
        $(#[$attr])*
        #[serde(deny_unknown_fields)]
        enum $repr {
            $( $(#[$vattr])* $variant { $($field: $fty),* } ),*
        }
        impl<'de> serde::Deserialize<'de> for $ty {
            fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                let repr: $repr = $crate::study::strict::tagged(deserializer, &[$($kind),*])?;
                Ok(match repr {
                    $( $repr::$variant { $($field),* } => $crate::tagged_enum!(@build $ty $variant { $($field),* } $($unit)?) ),*
                })
            }
        }
    };
    (@build $ty:ident $variant:ident { } unit) => { $ty::$variant };
    (@build $ty:ident $variant:ident { $($field:ident),* }) => { $ty::$variant { $($field),* } };
}

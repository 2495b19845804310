//! JSON for floating-point values that may be ±∞ or NaN. JSON has no infinity, yet eq. (18)
//! of the paper makes f = DP = P = +∞ for a derailed run and GLODS records failed evaluations
//! as +∞, so stored evaluations, CV tables and optimiser states need them. Finite values are
//! written as JSON numbers, the others as the strings `"inf"`, `"-inf"` and `"nan"`; `null`
//! (what JavaScript's `JSON.stringify` makes of NaN and ±∞) reads back as NaN.

/// `#[serde(with = "crate::json_f64::non_finite")]` on an `f64` field.
pub mod non_finite {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(value: &f64, serializer: S) -> Result<S::Ok, S::Error> {
        if value.is_finite() {
            serializer.serialize_f64(*value)
        } else if value.is_nan() {
            serializer.serialize_str("nan")
        } else if *value > 0.0 {
            serializer.serialize_str("inf")
        } else {
            serializer.serialize_str("-inf")
        }
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum NumberOrText {
        Number(f64),
        Text(String),
        Null(()),
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
        match NumberOrText::deserialize(deserializer)? {
            NumberOrText::Number(value) => Ok(value),
            NumberOrText::Null(()) => Ok(f64::NAN),
            NumberOrText::Text(text) => match text.trim().to_ascii_lowercase().as_str() {
                "inf" | "+inf" | "infinity" => Ok(f64::INFINITY),
                "-inf" | "-infinity" => Ok(f64::NEG_INFINITY),
                "nan" => Ok(f64::NAN),
                other => Err(serde::de::Error::custom(format!(
                    "expected a number, \"inf\", \"-inf\" or \"nan\", got \"{other}\""
                ))),
            },
        }
    }
}

/// `#[serde(with = "crate::json_f64::optional")]` on an `Option<f64>` field: `None` is `null`.
pub mod optional {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    struct Wrapped(#[serde(with = "super::non_finite")] f64);

    pub fn serialize<S: Serializer>(value: &Option<f64>, serializer: S) -> Result<S::Ok, S::Error> {
        match value {
            Some(v) => Wrapped(*v).serialize(serializer),
            None => serializer.serialize_none(),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Option<f64>, D::Error> {
        Ok(Option::<Wrapped>::deserialize(deserializer)?.map(|w| w.0))
    }
}

#[cfg(test)]
mod tests {
    use serde::{Deserialize, Serialize};

    #[derive(Debug, Serialize, Deserialize)]
    struct Value(#[serde(with = "super::non_finite")] f64);

    #[test]
    fn non_finite_values_round_trip_through_json() {
        for value in [1.5, -0.0, f64::INFINITY, f64::NEG_INFINITY] {
            let text = serde_json::to_string(&Value(value)).expect("serialise");
            let back: Value = serde_json::from_str(&text).expect("parse");
            assert_eq!(back.0.to_bits(), value.to_bits(), "{value} -> {text}");
        }
        let nan: Value = serde_json::from_str("\"nan\"").expect("parse nan");
        assert!(nan.0.is_nan());
        let null: Value = serde_json::from_str("null").expect("parse null");
        assert!(
            null.0.is_nan(),
            "JavaScript writes NaN and Infinity as null"
        );
        let error = serde_json::from_str::<Value>("\"lots\"").expect_err("garbage refused");
        assert!(error.to_string().contains("got \"lots\""), "{error}");
    }
}

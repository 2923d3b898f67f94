//! Internally tagged sections (`[signal] kind = "..."`, `[truth] model = "..."`) read so
//! that a parser that tracks positions (`toml`) can point at the offending key.
//!
//! serde's derived `#[serde(tag = "...")]` enums buffer the whole section before they look
//! at the tag, and every error inside the section is then reported at its header. Here the
//! tag is read first when it is the section's first key (the scenario loader moves it
//! there), and the rest of the section is handed to the variant's own type directly from the
//! parser: an unknown key, a wrong type or a wrong array length is reported at its line.
//! When the tag is not the first key (another parser, or a map built in code), the section
//! is buffered as [`toml::Value`]s, as the derive does, and errors name the section only.
//!
//! A missing tag takes [`Tagged::DEFAULT`] (every key of a scenario is optional), or is the
//! error "missing field" when there is no default.

use std::fmt;
use std::marker::PhantomData;

use serde::de::value::MapAccessDeserializer;
use serde::de::{self, DeserializeSeed, Deserializer, MapAccess, Visitor};

/// An enum stored as a table with a tag key naming the variant.
pub trait Tagged: Sized {
    /// The tag key (`"kind"`, `"model"`).
    const TAG: &'static str;
    /// The accepted tag values, in the order error messages list them.
    const KINDS: &'static [&'static str];
    /// The variant of a table without the tag.
    const DEFAULT: Option<&'static str>;

    /// Reads the variant `kind` (one of [`Self::KINDS`]) from `rest`, the section without
    /// its tag.
    ///
    /// # Errors
    /// The variant type's deserialization error; `unknown_variant` for a `kind` not in
    /// [`Self::KINDS`].
    fn deserialize_kind<'de, D: Deserializer<'de>>(kind: &str, rest: D) -> Result<Self, D::Error>;
}

/// Deserializes a [`Tagged`] enum (see the module documentation).
///
/// # Errors
/// An unknown tag value (at the tag's position), a tag that is not a string, a missing tag
/// without a default, or the variant type's error.
pub fn deserialize<'de, T: Tagged, D: Deserializer<'de>>(d: D) -> Result<T, D::Error> {
    d.deserialize_map(TaggedVisitor::<T>(PhantomData))
}

struct TaggedVisitor<T>(PhantomData<T>);

/// Reads the tag's value and checks it while the parser still points at it.
struct KindSeed<T>(PhantomData<T>);

impl<'de, T: Tagged> DeserializeSeed<'de> for KindSeed<T> {
    type Value = String;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<String, D::Error> {
        let kind: String = de::Deserialize::deserialize(d)?;
        if T::KINDS.contains(&kind.as_str()) {
            Ok(kind)
        } else {
            Err(de::Error::unknown_variant(&kind, T::KINDS))
        }
    }
}

fn no_tag<T: Tagged, E: de::Error>() -> Result<&'static str, E> {
    T::DEFAULT.ok_or_else(|| de::Error::missing_field(T::TAG))
}

impl<'de, T: Tagged> Visitor<'de> for TaggedVisitor<T> {
    type Value = T;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "a table with `{} = ` one of {}",
            T::TAG,
            T::KINDS
                .iter()
                .map(|k| format!("\"{k}\""))
                .collect::<Vec<_>>()
                .join(", ")
        )
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<T, A::Error> {
        let Some(first) = map.next_key::<String>()? else {
            let kind = no_tag::<T, A::Error>()?;
            let empty = de::value::MapDeserializer::<_, A::Error>::new(std::iter::empty::<(
                String,
                String,
            )>());
            return T::deserialize_kind(kind, empty);
        };
        if first == T::TAG {
            // the streaming path: the rest of the section straight from the parser
            let kind = map.next_value_seed(KindSeed::<T>(PhantomData))?;
            return T::deserialize_kind(&kind, MapAccessDeserializer::new(map));
        }
        // the buffered path, as serde's derive does it
        let mut table = toml::Table::new();
        table.insert(first, map.next_value::<toml::Value>()?);
        while let Some(k) = map.next_key::<String>()? {
            let v = map.next_value::<toml::Value>()?;
            table.insert(k, v);
        }
        let kind = match table.remove(T::TAG) {
            None => no_tag::<T, A::Error>()?.to_string(),
            Some(toml::Value::String(s)) => {
                if !T::KINDS.contains(&s.as_str()) {
                    return Err(de::Error::unknown_variant(&s, T::KINDS));
                }
                s
            }
            Some(other) => {
                return Err(de::Error::custom(format!(
                    "`{}` must be a string (one of {:?}), got {other}",
                    T::TAG,
                    T::KINDS
                )));
            }
        };
        T::deserialize_kind(&kind, toml::Value::Table(table)).map_err(de::Error::custom)
    }
}

//! `friction_deg`: a sweep's list of friction angles, or a pendulum's one contact friction
//! angle. Read by hand rather than as an untagged enum, so that a wrong element keeps its path
//! (`friction_deg[1]`).

use std::fmt;

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};

/// A number or a list of numbers \[deg\].
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum FrictionDeg {
    /// A pendulum's contact friction angle.
    One(f64),
    /// A sweep's angles.
    List(Vec<f64>),
}

impl<'de> Deserialize<'de> for FrictionDeg {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Angles;
        impl<'de> Visitor<'de> for Angles {
            type Value = FrictionDeg;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a list of friction angles [deg] (sweep) or one angle (pendulum)")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<FrictionDeg, E> {
                Ok(FrictionDeg::One(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<FrictionDeg, E> {
                Ok(FrictionDeg::One(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<FrictionDeg, E> {
                Ok(FrictionDeg::One(v as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<FrictionDeg, A::Error> {
                let mut list = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(4096));
                while let Some(phi) = seq.next_element::<f64>()? {
                    list.push(phi);
                }
                Ok(FrictionDeg::List(list))
            }
        }
        deserializer.deserialize_any(Angles)
    }
}

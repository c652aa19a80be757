//! Numbers in messages for people: as written where that is short, in exponent form where
//! the plain decimal would run to hundreds of digits (5e-324 printed plainly is 324 digits).
//!
//! ```
//! use mimesis_core::number::Readable;
//! assert_eq!(Readable(0.25).to_string(), "0.25");
//! assert_eq!(Readable(5e-324).to_string(), "5e-324");
//! assert_eq!(Readable(1e99).to_string(), "1e99");
//! assert_eq!(Readable(-0.0).to_string(), "-0");
//! ```

/// An `f64` shown the short way (see the module docs): plain between 1e-4 and 1e15 in
/// magnitude (and for zero), shortest exponent form otherwise; NaN and ±inf as Rust writes them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Readable(pub f64);

impl std::fmt::Display for Readable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        let a = v.abs();
        if !v.is_finite() || a == 0.0 || (1e-4..1e15).contains(&a) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn short_and_exact(v in proptest::num::f64::ANY) {
            let s = Readable(v).to_string();
            prop_assert!(s.len() <= 24, "{s}");
            if v.is_finite() {
                prop_assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits());
            }
        }
    }
}

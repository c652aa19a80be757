//! Values of the engine: one `Copy` word (a tag plus a symbol id or a fixed-point number),
//! fixed-size tuples and partial bindings, and the symbol interner.

use rustc_hash::FxHashMap;

/// Highest arity of a relation (a predicate's number of arguments).
pub const MAX_ARITY: usize = 4;
/// Most distinct variables in one rule (anonymous `_` included), enough for composite tasks of
/// four steps over four objects with their distances.
pub const MAX_VARS: usize = 12;
/// Most literals in one body: the meta-interpreter numbers a rule's literals in a byte, and
/// a longer body is no rule a person writes (one of 20,000 overflowed the search's stack).
pub const MAX_BODY: usize = 200;
/// Fixed-point scale of numbers: micro-units (1 µm when the unit is the metre).
pub const FIXED_SCALE: f64 = 1_000_000.0;

const TAG_SHIFT: u32 = 62;
const TAG_SYM: u64 = 1;
const TAG_NUM: u64 = 2;
const PAYLOAD: u64 = (1 << TAG_SHIFT) - 1;

/// A value: a symbol (interned) or a number (fixed point, micro-units). `Val::NONE` marks an
/// unbound variable in a partial binding and an unused tuple slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct Val(u64);

impl Val {
    /// No value: an unbound variable or an unused slot.
    pub const NONE: Val = Val(0);

    /// The symbol with this interned id.
    pub fn sym(id: u32) -> Val {
        Val((TAG_SYM << TAG_SHIFT) | id as u64)
    }

    /// A number given in micro-units.
    pub fn num_fixed(micro: i64) -> Val {
        Val((TAG_NUM << TAG_SHIFT) | (micro as u64 & PAYLOAD))
    }

    /// A number, rounded to the nearest micro-unit (saturating at ±2^60 micro-units).
    pub fn num(x: f64) -> Val {
        let lim = (1i64 << 60) as f64;
        let m = (x * FIXED_SCALE).round().clamp(-lim, lim);
        Val::num_fixed(m as i64)
    }

    /// Whether this is `NONE`.
    pub fn is_none(self) -> bool {
        self.0 == 0
    }

    /// The symbol id, if a symbol.
    pub fn as_sym(self) -> Option<u32> {
        (self.0 >> TAG_SHIFT == TAG_SYM).then_some((self.0 & PAYLOAD) as u32)
    }

    /// The number in micro-units, if a number.
    pub fn as_fixed(self) -> Option<i64> {
        if self.0 >> TAG_SHIFT == TAG_NUM {
            // Sign-extend the 62-bit payload.
            Some(((self.0 << 2) as i64) >> 2)
        } else {
            None
        }
    }

    /// The number as a float, if a number.
    pub fn as_f64(self) -> Option<f64> {
        self.as_fixed().map(|m| m as f64 / FIXED_SCALE)
    }
}

/// A fact's arguments; slots past the arity hold `Val::NONE`.
pub type Tuple = [Val; MAX_ARITY];
/// A partial binding of a rule's variables, indexed by variable number.
pub type Env = [Val; MAX_VARS];

/// The number a text writes (`3`, `-0.05`, `1e3` is not one), if it is one within range.
pub fn parse_number(text: &str) -> Option<Val> {
    let t = text.strip_prefix('-').unwrap_or(text);
    let (int, frac) = t.split_once('.').unwrap_or((t, ""));
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    if !digits(int) || (t.contains('.') && !digits(frac)) {
        return None;
    }
    text.parse::<f64>().ok().filter(|x| x.is_finite() && x.abs() < 1e12).map(Val::num)
}

/// Formats a fixed-point number with as few decimals as it needs (`0.05`, `3`, `-1.5`).
pub fn format_fixed(micro: i64) -> String {
    let neg = micro < 0;
    let a = micro.unsigned_abs();
    let (int, frac) = (a / 1_000_000, a % 1_000_000);
    let mut s = if neg { String::from("-") } else { String::new() };
    s.push_str(&int.to_string());
    if frac != 0 {
        let f = format!("{frac:06}");
        s.push('.');
        s.push_str(f.trim_end_matches('0'));
    }
    s
}

/// Symbol interner: names ↔ ids.
#[derive(Debug, Clone, Default)]
pub struct Symbols {
    names: Vec<String>,
    ids: FxHashMap<String, u32>,
}

impl Symbols {
    /// The id of `name`, interning it if new.
    pub fn intern(&mut self, name: &str) -> u32 {
        if let Some(&id) = self.ids.get(name) {
            return id;
        }
        let id = self.names.len() as u32;
        self.names.push(name.to_string());
        self.ids.insert(name.to_string(), id);
        id
    }

    /// The id of `name`, if interned.
    pub fn get(&self, name: &str) -> Option<u32> {
        self.ids.get(name).copied()
    }

    /// The name of symbol `id`.
    pub fn name(&self, id: u32) -> &str {
        self.names.get(id as usize).map(String::as_str).unwrap_or("?")
    }

    /// The value as text: a symbol's name, a number's shortest decimal form, `_` for none.
    pub fn show(&self, v: Val) -> String {
        if let Some(id) = v.as_sym() {
            self.name(id).to_string()
        } else if let Some(m) = v.as_fixed() {
            format_fixed(m)
        } else {
            "_".to_string()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_and_order() {
        for x in [0.0, 0.05, -0.05, 3.0, -1234.5678, 1e9] {
            let v = Val::num(x);
            assert!((v.as_f64().unwrap() - x).abs() < 1e-6, "{x}");
            assert!(v.as_sym().is_none());
        }
        assert_eq!(format_fixed(Val::num(-0.05).as_fixed().unwrap()), "-0.05");
        assert_eq!(format_fixed(Val::num(3.0).as_fixed().unwrap()), "3");
        assert_ne!(Val::sym(0), Val::NONE);
        assert_eq!(Val::sym(7).as_sym(), Some(7));
    }
}

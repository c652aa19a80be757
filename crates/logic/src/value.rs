//! Values of the engine: one `Copy` word (a tag plus a symbol id, a fixed-point number or an
//! interned row), fixed-size tuples and partial bindings (narrow for the common case, wide for
//! relations past four arguments and rules past twelve variables), and the symbol interner.

use rustc_hash::FxHashMap;

/// Highest arity of a relation (a predicate's number of arguments). Relations of at most
/// [`NARROW_ARITY`] arguments are held as [`Tuple`]s; wider ones as [`WideTuple`]s, stored
/// under an interned row ([`Val::row`]).
pub const MAX_ARITY: usize = 16;
/// Arity of the fixed tuple every relation of at most four arguments is held in (what crepe
/// hashes and moves on the narrow path).
pub const NARROW_ARITY: usize = 4;
/// Most distinct variables in one rule, task or trigger (anonymous `_` included). Those of at
/// most [`NARROW_VARS`] run on the narrow path ([`Env`]), the others on the wide one
/// ([`WideEnv`]).
pub const MAX_VARS: usize = 128;
/// Variables of the fixed partial binding of the narrow path: enough for composite tasks of
/// four steps over four objects with their distances.
pub const NARROW_VARS: usize = 12;
/// Most literals in one body: the meta-interpreter numbers a rule's literals in a byte, and
/// a longer body is no rule a person writes (one of 20,000 overflowed the search's stack).
pub const MAX_BODY: usize = 200;
/// Fixed-point scale of numbers with a fraction: micro-units (1 µm when the unit is the metre).
pub const FIXED_SCALE: f64 = 1_000_000.0;
/// Micro-units per unit, as an integer.
const MICRO: i128 = 1_000_000;
/// Numbers lie strictly within ±2^61 (integers exactly; decimals within ±2^61 micro-units,
/// about ±2.3e12): a result outside is an overflow.
pub const NUM_LIMIT: i128 = 1 << 61;

const TAG_SHIFT: u32 = 62;
const TAG_SYM: u64 = 1;
const TAG_NUM: u64 = 2;
const TAG_INT: u64 = 3;
const PAYLOAD: u64 = (1 << TAG_SHIFT) - 1;

/// A value: a symbol (interned) or a number. A number is an exact decimal with at most six
/// fractional digits: an integer (exact within ±2^61) or, when it has a fraction, a count of
/// micro-units. Each number has one representation (3 and 3.0 are the same word), so values
/// compare and hash by identity. `Val::NONE` marks an unbound variable in a partial binding
/// and an unused tuple slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct Val(u64);

impl Val {
    /// No value: an unbound variable or an unused slot.
    pub const NONE: Val = Val(0);

    /// The interned row `id` (a wide relation's tuple, or a wide rule's binding, as the key
    /// the fact maps hold): tag 0 with a payload past `NONE`'s.
    pub fn row(id: u32) -> Val {
        Val(id as u64 + 1)
    }

    /// The row id, if an interned row.
    pub fn as_row(self) -> Option<u32> {
        (self.0 >> TAG_SHIFT == 0 && self.0 != 0).then(|| (self.0 - 1) as u32)
    }

    /// The symbol with this interned id.
    pub fn sym(id: u32) -> Val {
        Val((TAG_SYM << TAG_SHIFT) | id as u64)
    }

    /// The number of `micro` micro-units, if within range.
    pub fn from_micro(micro: i128) -> Option<Val> {
        if micro % MICRO == 0 {
            let i = micro / MICRO;
            (i.abs() < NUM_LIMIT)
                .then_some(Val((TAG_INT << TAG_SHIFT) | (i as i64 as u64 & PAYLOAD)))
        } else {
            (micro.abs() < NUM_LIMIT)
                .then_some(Val((TAG_NUM << TAG_SHIFT) | (micro as i64 as u64 & PAYLOAD)))
        }
    }

    /// The integer `i`, if within range.
    pub fn int(i: i64) -> Option<Val> {
        Val::from_micro(i as i128 * MICRO)
    }

    /// A number given in micro-units (saturating at the range).
    pub fn num_fixed(micro: i64) -> Val {
        let m = (micro as i128).clamp(-NUM_LIMIT + 1, NUM_LIMIT - 1);
        Val::from_micro(m).unwrap_or(Val::NONE)
    }

    /// A number: an integral float exactly (within ±2^53 every integer is exact), any other
    /// rounded to the nearest micro-unit; saturating at the range.
    pub fn num(x: f64) -> Val {
        let lim = NUM_LIMIT as f64;
        if x.fract() == 0.0 && x.abs() < lim {
            return Val::from_micro(x as i128 * MICRO).unwrap_or(Val::NONE);
        }
        let m = (x * FIXED_SCALE).round().clamp(-lim + 1.0, lim - 1.0);
        Val::from_micro(m as i128).unwrap_or(Val::NONE)
    }

    /// This value in 32 bits (its tag, then its payload), when the payload is below 2^30 − 1
    /// (symbols, rows and integers in that range, numbers of micro-units too); one word per
    /// value, so distinct values pack distinctly. `NONE` packs as 0; no value packs as
    /// `u32::MAX`.
    #[inline]
    pub(crate) fn packed32(self) -> Option<u32> {
        let payload = self.0 & PAYLOAD;
        (payload < (1 << 30) - 1).then_some(((self.0 >> TAG_SHIFT) as u32) << 30 | payload as u32)
    }

    /// Whether this is `NONE`.
    pub fn is_none(self) -> bool {
        self.0 == 0
    }

    /// The symbol id, if a symbol.
    pub fn as_sym(self) -> Option<u32> {
        (self.0 >> TAG_SHIFT == TAG_SYM).then_some((self.0 & PAYLOAD) as u32)
    }

    /// The number in micro-units, if a number (exact: an integer times 10^6).
    pub fn as_micro(self) -> Option<i128> {
        // Sign-extend the 62-bit payload.
        let payload = ((self.0 << 2) as i64 >> 2) as i128;
        match self.0 >> TAG_SHIFT {
            TAG_INT => Some(payload * MICRO),
            TAG_NUM => Some(payload),
            _ => None,
        }
    }

    /// The number in micro-units, if a number that fits an `i64` (within ±9.2e12).
    pub fn as_fixed(self) -> Option<i64> {
        self.as_micro().and_then(|m| i64::try_from(m).ok())
    }

    /// The integer, if an integral number.
    pub fn as_int(self) -> Option<i64> {
        (self.0 >> TAG_SHIFT == TAG_INT).then_some((self.0 << 2) as i64 >> 2)
    }

    /// The number as a float, if a number.
    pub fn as_f64(self) -> Option<f64> {
        match self.as_int() {
            Some(i) => Some(i as f64),
            None => self.as_micro().map(|m| m as f64 / FIXED_SCALE),
        }
    }
}

/// A fact's arguments (relations of at most [`NARROW_ARITY`] arguments; a wide relation's
/// fact is `[Val::row(id), NONE, …]`); slots past the arity hold `Val::NONE`.
pub type Tuple = [Val; NARROW_ARITY];
/// A wide relation's fact, as the wide path joins it; slots past the arity hold `Val::NONE`.
pub type WideTuple = [Val; MAX_ARITY];
/// A partial binding of a narrow rule's variables, indexed by variable number.
pub type Env = [Val; NARROW_VARS];
/// A partial binding of a wide rule's variables (more than [`NARROW_VARS`]).
pub type WideEnv = [Val; MAX_VARS];

/// Interned rows of values: a wide relation's tuples and a wide rule's bindings, each named
/// by one [`Val::row`] so that the model's fact maps, origins and scoring keep one word per
/// argument slot.
#[derive(Debug, Clone, Default)]
pub struct Rows {
    list: Vec<Box<[Val]>>,
    ids: FxHashMap<Box<[Val]>, u32>,
}

impl Rows {
    /// The row of these values, interned if new.
    pub fn intern(&mut self, vals: &[Val]) -> Val {
        if let Some(&id) = self.ids.get(vals) {
            return Val::row(id);
        }
        let id = self.list.len() as u32;
        self.list.push(vals.into());
        self.ids.insert(vals.into(), id);
        Val::row(id)
    }

    /// The row's values (empty for a value that is no row of this table).
    pub fn get(&self, v: Val) -> &[Val] {
        v.as_row().and_then(|id| self.list.get(id as usize)).map_or(&[], |r| &r[..])
    }

    /// The row of these values, if interned.
    pub fn find(&self, vals: &[Val]) -> Option<Val> {
        self.ids.get(vals).map(|&id| Val::row(id))
    }
}

/// The number a text writes (`3`, `-0.05`; no exponent), exactly, if it is one within range
/// (digits past the sixth decimal are rounded, half away from zero).
pub fn parse_number(text: &str) -> Option<Val> {
    let (neg, t) = match text.strip_prefix('-') {
        Some(t) => (true, t),
        None => (false, text),
    };
    let (int, frac) = t.split_once('.').unwrap_or((t, ""));
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    if !digits(int) || (t.contains('.') && !digits(frac)) || int.len() > 20 {
        return None;
    }
    let mut micro: i128 = int.parse::<i128>().ok()?.checked_mul(MICRO)?;
    let mut scale = MICRO / 10;
    for (k, b) in frac.bytes().enumerate() {
        let d = (b - b'0') as i128;
        if k < 6 {
            micro += d * scale;
            scale /= 10;
        } else {
            if d >= 5 {
                micro += 1;
            }
            break;
        }
    }
    Val::from_micro(if neg { -micro } else { micro })
}

/// Why an arithmetic operation has no value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ArithFault {
    /// `/` or `%` by zero.
    #[error("division by zero")]
    DivByZero,
    /// The result is outside the range of numbers (±2^61, or ±2^61 micro-units with a
    /// fraction).
    #[error("overflow: the result is outside ±2^61")]
    Overflow,
}

/// `a op b` on numbers: `Ok(None)` when an operand is a symbol (the literal fails, as an
/// ordering does), an error on division by zero or overflow. Exact but for `/`, rounded to
/// the nearest micro-unit (half away from zero), and `*` of two fractions, rounded likewise.
pub fn arith(op: super::ast::ArithOp, a: Val, b: Val) -> Result<Option<Val>, ArithFault> {
    use super::ast::ArithOp::*;
    let (Some(x), Some(y)) = (a.as_micro(), b.as_micro()) else { return Ok(None) };
    let round_div = |n: i128, d: i128| -> i128 {
        let (q, r) = (n / d, n % d);
        if 2 * r.abs() >= d.abs() {
            q + if (n < 0) == (d < 0) { 1 } else { -1 }
        } else {
            q
        }
    };
    let r = match op {
        Add => x.checked_add(y),
        Sub => x.checked_sub(y),
        Mul => match (a.as_int(), b.as_int()) {
            (Some(i), Some(j)) => {
                (i as i128).checked_mul(j as i128).and_then(|p| p.checked_mul(MICRO))
            }
            _ => x.checked_mul(y).map(|p| round_div(p, MICRO)),
        },
        Div if y == 0 => return Err(ArithFault::DivByZero),
        Div => x.checked_mul(MICRO).map(|n| round_div(n, y)),
        Rem if y == 0 => return Err(ArithFault::DivByZero),
        Rem => Some(x % y),
    };
    r.and_then(Val::from_micro).map(Some).ok_or(ArithFault::Overflow)
}

/// Formats a number given in micro-units with as few decimals as it needs (`0.05`, `3`,
/// `-1.5`).
pub fn format_fixed(micro: i128) -> String {
    let mut s = String::new();
    write_fixed(&mut s, micro);
    s
}

/// Appends [`format_fixed`]'s text of `micro` to `out`.
pub fn write_fixed(out: &mut String, micro: i128) {
    use std::fmt::Write;
    let a = micro.unsigned_abs();
    let (int, mut frac) = (a / 1_000_000, a % 1_000_000);
    if micro < 0 {
        out.push('-');
    }
    let _ = write!(out, "{int}");
    if frac != 0 {
        // The fraction's six digits without their trailing zeros.
        let mut width = 6;
        while frac % 10 == 0 {
            frac /= 10;
            width -= 1;
        }
        let _ = write!(out, ".{frac:0width$}");
    }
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
        } else if let Some(m) = v.as_micro() {
            format_fixed(m)
        } else {
            "_".to_string()
        }
    }
}

impl Symbols {
    /// How many symbols are interned.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether none is.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }
}

/// A model's symbols: the program's, borrowed, and the ones its scene adds (object, zone and
/// motion ids), numbered after them — so building a model copies no name of the program.
#[derive(Debug, Clone)]
pub struct SceneSymbols<'p> {
    base: &'p Symbols,
    own: Symbols,
}

impl<'p> SceneSymbols<'p> {
    /// The program's symbols, with room for `extra` more.
    pub fn new(base: &'p Symbols, extra: usize) -> SceneSymbols<'p> {
        let own = Symbols {
            names: Vec::with_capacity(extra),
            ids: FxHashMap::with_capacity_and_hasher(extra, Default::default()),
        };
        SceneSymbols { base, own }
    }

    /// The id of `name`, interning it if new.
    pub fn intern(&mut self, name: &str) -> u32 {
        match self.base.get(name) {
            Some(id) => id,
            None => self.base.len() as u32 + self.own.intern(name),
        }
    }

    /// The id of `name`, if interned.
    pub fn get(&self, name: &str) -> Option<u32> {
        self.base.get(name).or_else(|| Some(self.base.len() as u32 + self.own.get(name)?))
    }

    /// The name of symbol `id`.
    pub fn name(&self, id: u32) -> &str {
        match id.checked_sub(self.base.len() as u32) {
            Some(k) => self.own.name(k),
            None => self.base.name(id),
        }
    }

    /// Appends [`SceneSymbols::show`]'s text of `v` to `out`.
    pub fn write_val(&self, out: &mut String, v: Val) {
        if let Some(id) = v.as_sym() {
            out.push_str(self.name(id));
        } else if let Some(m) = v.as_micro() {
            write_fixed(out, m);
        } else {
            out.push('_');
        }
    }

    /// The value as text: a symbol's name, a number's shortest decimal form, `_` for none.
    pub fn show(&self, v: Val) -> String {
        if let Some(id) = v.as_sym() {
            self.name(id).to_string()
        } else {
            let mut s = String::new();
            self.write_val(&mut s, v);
            s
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
        assert_eq!(format_fixed(Val::num(-0.05).as_micro().unwrap()), "-0.05");
        assert_eq!(format_fixed(Val::num(3.0).as_micro().unwrap()), "3");
        // One representation per number; integers exact past 2^53.
        assert_eq!(Val::num(3.0), parse_number("3.000").unwrap());
        let big = parse_number("9007199254740993").unwrap();
        assert_eq!(big.as_int(), Some(9_007_199_254_740_993));
        assert_eq!(parse_number("-0.0000005"), Val::from_micro(-1));
        assert_eq!(parse_number("1e3"), None);
        assert_eq!(Val::from_micro(NUM_LIMIT * 1_000_000), None);
        assert_ne!(Val::sym(0), Val::NONE);
        assert_eq!(Val::sym(7).as_sym(), Some(7));
        for (x, text) in [(0.5, "0.5"), (-1.25, "-1.25"), (0.000001, "0.000001"), (12.0, "12")] {
            assert_eq!(format_fixed(Val::num(x).as_micro().unwrap()), text);
        }
    }

    #[test]
    fn a_scenes_symbols_follow_the_programs() {
        let mut base = Symbols::default();
        let (bin, red) = (base.intern("bin"), base.intern("red"));
        let mut s = SceneSymbols::new(&base, 2);
        assert_eq!((s.intern("red"), s.intern("bin")), (red, bin));
        let o1 = s.intern("o1");
        assert_eq!(o1, 2);
        assert_eq!(s.intern("o1"), o1);
        assert_eq!((s.get("o1"), s.get("bin"), s.get("o2")), (Some(o1), Some(bin), None));
        assert_eq!((s.name(o1), s.name(red)), ("o1", "red"));
        assert_eq!(s.show(Val::sym(o1)), "o1");
        assert_eq!(s.show(Val::num(-0.05)), "-0.05");
        assert_eq!(s.show(Val::NONE), "_");
        let mut text = String::from("at ");
        s.write_val(&mut text, Val::num(2.5));
        assert_eq!(text, "at 2.5");
    }
}

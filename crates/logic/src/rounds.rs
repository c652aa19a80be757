//! The set of a recursive stratum's facts with the round each arrived in, keyed compactly.
//!
//! The semi-naive evaluation looks every derivation's head up here (most of them are facts
//! already known: a points-to analysis derives each fact about 20 times), so this table's
//! lookups are the evaluation's cache misses. A narrow tuple is 32 bytes, its entry 40; a
//! tuple whose values each fit 32 bits (symbols and integers below 2^30, the common case) is
//! keyed by those 32-bit words instead: 8 bytes for relations of up to two arguments (an
//! entry of 16), 16 for up to four (an entry of 20). The table then fits the cache two to
//! three times as often. Packing is decided by the tuple's values alone, so one tuple always
//! lands in the same map. Packed keys live in an open-addressing table of their own
//! ([`Table`]): keys in one array, rounds in another, so a lookup that finds a key touches one
//! cache line (a `HashMap` touches its control bytes and its bucket: two).

use rustc_hash::FxHashMap;

use super::value::Val;

/// Facts (`A` values wide) and their rounds.
pub(crate) struct Rounds<const A: usize> {
    /// Tuples of at most two values, each packed in 32 bits.
    two: Table<u64>,
    /// Tuples of three or four values, each packed in 32 bits.
    four: Table<u128>,
    /// Every other tuple (a value past 32 bits, or a wide tuple).
    full: FxHashMap<[Val; A], u32>,
}

/// A tuple's key in one of the maps ([`key`]).
#[derive(Clone, Copy)]
pub(crate) enum Key {
    Two(u64),
    Four(u128),
    Full,
}

/// The key of tuple `t`: its values packed in 32-bit words where each fits.
#[inline]
pub(crate) fn key<const A: usize>(t: &[Val; A]) -> Key {
    if A > 4 {
        return Key::Full;
    }
    let mut w = [0u32; 4];
    for i in 0..A {
        match t[i].packed32() {
            Some(x) => w[i] = x,
            None => return Key::Full,
        }
    }
    // An unused slot is `NONE`, packed as 0: no fact of three or more arguments has `NONE`
    // in its third or fourth.
    if w[2] == 0 && w[3] == 0 {
        Key::Two(w[0] as u64 | (w[1] as u64) << 32)
    } else {
        Key::Four(w[0] as u128 | (w[1] as u128) << 32 | (w[2] as u128) << 64 | (w[3] as u128) << 96)
    }
}

/// A packed key: no packed value is `u32::MAX` ([`Val::packed32`]), so all ones marks an empty
/// slot.
pub(crate) trait PackedKey: Copy + Eq {
    /// The empty slot's mark.
    const EMPTY: Self;
    /// A hash whose high bits depend on every bit of the key.
    fn hash(self) -> u64;
}

impl PackedKey for u64 {
    const EMPTY: Self = u64::MAX;
    #[inline]
    fn hash(self) -> u64 {
        (self ^ self >> 29).wrapping_mul(0x9E37_79B9_7F4A_7C15)
    }
}

impl PackedKey for u128 {
    const EMPTY: Self = u128::MAX;
    #[inline]
    fn hash(self) -> u64 {
        let (lo, hi) = (self as u64, (self >> 64) as u64);
        (lo.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ hi).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
    }
}

/// Open addressing with linear probing, at most 3/4 full (or 3/8, [`Table::sparse`]): packed
/// keys and their values (a fact's round here; a base relation's facts of one key in
/// `seminaive`).
pub(crate) struct Table<K, T = u32> {
    keys: Vec<K>,
    rounds: Vec<T>,
    len: usize,
    /// The most eighths of the slots in use (6, or 3 for a table mostly probed for keys it
    /// lacks: a miss looks at about 8.5 slots at 3/4 full, 1.8 at 3/8).
    load: usize,
    /// 64 less log2 of the capacity: a key's first slot is its hash's high bits.
    shift: u32,
}

impl<K: PackedKey, T> Default for Table<K, T> {
    fn default() -> Self {
        Table { keys: Vec::new(), rounds: Vec::new(), len: 0, load: 6, shift: 64 }
    }
}

impl<K: PackedKey, T: Copy + Default> Table<K, T> {
    /// An empty table kept at most 3/8 full, for lookups that mostly miss.
    pub(crate) fn sparse() -> Self {
        Table { load: 3, ..Table::default() }
    }

    /// The slot holding `k`, or the empty slot where it would go (the table is not empty).
    #[inline(always)]
    fn slot(&self, k: K) -> usize {
        let mask = self.keys.len() - 1;
        let mut i = (k.hash() >> self.shift) as usize;
        loop {
            let x = self.keys[i];
            if x == k || x == K::EMPTY {
                return i;
            }
            i = (i + 1) & mask;
        }
    }

    /// The value of key `k`, if present.
    #[inline(always)]
    pub(crate) fn get(&self, k: K) -> Option<T> {
        if self.len == 0 {
            return None;
        }
        let i = self.slot(k);
        (self.keys[i] == k).then(|| self.rounds[i])
    }

    /// Fetches key `k`'s first slot into the cache (a hint; nothing is read).
    #[inline]
    pub(crate) fn prefetch(&self, k: K) {
        if self.len == 0 {
            return;
        }
        let p = &self.keys[(k.hash() >> self.shift) as usize];
        #[cfg(target_arch = "x86_64")]
        // SAFETY: a prefetch reads nothing and cannot fault; `p` is in bounds anyway.
        unsafe {
            std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(
                (p as *const K).cast(),
            );
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = p;
    }

    /// Sets the value of key `k`.
    pub(crate) fn insert(&mut self, k: K, round: T) {
        if (self.len + 1) * 8 > self.keys.len() * self.load {
            self.grow();
        }
        let i = self.slot(k);
        if self.keys[i] != k {
            self.keys[i] = k;
            self.len += 1;
        }
        self.rounds[i] = round;
    }

    fn grow(&mut self) {
        let cap = (self.keys.len() * 2).max(16);
        let keys = std::mem::replace(&mut self.keys, vec![K::EMPTY; cap]);
        let rounds = std::mem::replace(&mut self.rounds, vec![T::default(); cap]);
        self.shift = 64 - cap.trailing_zeros();
        for (k, r) in keys.into_iter().zip(rounds) {
            if k != K::EMPTY {
                let i = self.slot(k);
                self.keys[i] = k;
                self.rounds[i] = r;
            }
        }
    }
}

impl<const A: usize> Default for Rounds<A> {
    fn default() -> Self {
        Rounds { two: Table::default(), four: Table::default(), full: FxHashMap::default() }
    }
}

impl<const A: usize> Rounds<A> {
    /// The round fact `t` arrived in, if it is known.
    #[inline]
    pub(crate) fn get(&self, t: &[Val; A]) -> Option<u32> {
        self.get_key(key(t), t)
    }

    /// [`Rounds::get`] of tuple `t` whose [`key`] is `k` (computed once by a caller that
    /// looks it up twice).
    #[inline]
    pub(crate) fn get_key(&self, k: Key, t: &[Val; A]) -> Option<u32> {
        match k {
            Key::Two(k) => self.two.get(k),
            Key::Four(k) => self.four.get(k),
            Key::Full => self.full.get(t).copied(),
        }
    }

    /// Asks the processor to fetch the table slot where the fact of key `k` would be, so that
    /// a lookup of it soon after finds it in the cache.
    #[inline]
    pub(crate) fn prefetch(&self, k: Key) {
        match k {
            Key::Two(k) => self.two.prefetch(k),
            Key::Four(k) => self.four.prefetch(k),
            Key::Full => {}
        }
    }

    /// Whether fact `t` is known.
    #[inline]
    pub(crate) fn contains(&self, t: &[Val; A]) -> bool {
        self.get(t).is_some()
    }

    /// Records fact `t` as arrived in `round`.
    pub(crate) fn insert(&mut self, t: &[Val; A], round: u32) {
        match key(t) {
            Key::Two(k) => self.two.insert(k, round),
            Key::Four(k) => self.four.insert(k, round),
            Key::Full => {
                self.full.insert(*t, round);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packed_and_unpacked_tuples_are_told_apart() {
        let mut r: Rounds<4> = Rounds::default();
        let big = Val::int(1 << 40).unwrap();
        let neg = Val::int(-3).unwrap();
        let tuples = [
            [Val::sym(1), Val::sym(2), Val::NONE, Val::NONE],
            [Val::sym(2), Val::sym(1), Val::NONE, Val::NONE],
            [Val::int(1).unwrap(), Val::sym(2), Val::NONE, Val::NONE],
            [Val::sym(1), Val::sym(2), Val::sym(3), Val::NONE],
            [Val::sym(1), big, Val::NONE, Val::NONE],
            [neg, Val::sym(2), Val::NONE, Val::NONE],
            [Val::num(0.5), Val::sym(2), Val::sym(3), Val::sym(4)],
        ];
        for (i, t) in tuples.iter().enumerate() {
            assert_eq!(r.get(t), None);
            r.insert(t, i as u32);
        }
        for (i, t) in tuples.iter().enumerate() {
            assert_eq!(r.get(t), Some(i as u32), "{t:?}");
        }
        assert!(!r.contains(&[Val::sym(3), Val::sym(2), Val::NONE, Val::NONE]));
        assert!(!r.contains(&[Val::sym(1), Val::int(1 << 41).unwrap(), Val::NONE, Val::NONE]));
        // Enough keys to grow the tables several times.
        for i in 0..5000u32 {
            let t = [Val::sym(i), Val::sym(i / 3), Val::NONE, Val::NONE];
            r.insert(&t, i);
            let t4 = [Val::sym(i), Val::sym(1), Val::sym(i / 7), Val::NONE];
            r.insert(&t4, i + 1);
        }
        for i in 0..5000u32 {
            assert_eq!(r.get(&[Val::sym(i), Val::sym(i / 3), Val::NONE, Val::NONE]), Some(i));
            let t4 = [Val::sym(i), Val::sym(1), Val::sym(i / 7), Val::NONE];
            assert_eq!(r.get(&t4), Some(i + 1));
        }
        let mut w: Rounds<16> = Rounds::default();
        let mut t = [Val::NONE; 16];
        t[0] = Val::sym(9);
        w.insert(&t, 3);
        assert_eq!(w.get(&t), Some(3));
    }
}

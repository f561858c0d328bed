//! Fuzzing support for the readers of every crate (behind the `proptest-support` feature):
//! the case count from [`CASES_VAR`], random byte strings, and mutations of a valid file
//! (byte and bit flips, truncation, insertion, deletion, duplication).
//!
//! ```ignore
//! proptest! {
//!     #![proptest_config(mesodem_core::fuzz::config())]
//!     #[test]
//!     fn never_panics(bytes in mesodem_core::fuzz::input(valid_file(), 4096)) {
//!         let _ = read(&bytes); // Ok or a typed error
//!     }
//! }
//! ```

use proptest::prelude::*;
use proptest::sample::Index;

/// Environment variable holding the number of cases per fuzz target.
pub const CASES_VAR: &str = "MESODEM_FUZZ_CASES";
/// Cases per target when [`CASES_VAR`] is unset (keeps the test suite fast).
pub const DEFAULT_CASES: u32 = 512;

/// Cases per target: [`CASES_VAR`] when it holds a positive integer, else [`DEFAULT_CASES`].
#[must_use]
pub fn cases() -> u32 {
    std::env::var(CASES_VAR)
        .ok()
        .and_then(|v| v.trim().parse::<u32>().ok())
        .filter(|&n| n > 0)
        .unwrap_or(DEFAULT_CASES)
}

/// A proptest configuration with [`cases`] cases; failing cases are kept next to the test
/// file ([`regressions_beside_the_source`]).
#[must_use]
pub fn config() -> ProptestConfig {
    ProptestConfig {
        failure_persistence: regressions_beside_the_source(),
        ..ProptestConfig::with_cases(cases())
    }
}

/// Failing cases kept in `<test file>.proptest-regressions` beside the test file, wherever the
/// file sits. (proptest's default looks for the `lib.rs` or `main.rs` above the file and
/// writes under a `proptest-regressions/` folder beside that one: for a module of a test
/// binary's `tests/<binary>/main.rs` that is `tests/proptest-regressions/`, away from the file.)
#[must_use]
pub fn regressions_beside_the_source() -> Option<Box<dyn proptest::test_runner::FailurePersistence>>
{
    Some(Box::new(
        proptest::test_runner::FileFailurePersistence::WithSource("proptest-regressions"),
    ))
}

/// One edit of a byte string; positions are fractions of the current length.
#[derive(Debug, Clone)]
pub enum Mutation {
    /// Replace one byte.
    Set(Index, u8),
    /// Flip one bit of one byte.
    Flip(Index, u8),
    /// Cut the string at a position.
    Truncate(Index),
    /// Insert bytes at a position.
    Insert(Index, Vec<u8>),
    /// Delete up to `len` bytes from a position.
    Delete(Index, usize),
    /// Repeat up to `len` bytes from a position right after themselves.
    Duplicate(Index, usize),
}

impl Mutation {
    /// Applies the edit to `bytes` (an empty string only grows by insertion).
    pub fn apply(&self, bytes: &mut Vec<u8>) {
        let n = bytes.len();
        let at = |i: &Index| if n == 0 { 0 } else { i.index(n) };
        match self {
            Mutation::Set(i, b) if n > 0 => bytes[at(i)] = *b,
            Mutation::Flip(i, bit) if n > 0 => bytes[at(i)] ^= 1 << (bit % 8),
            Mutation::Truncate(i) => bytes.truncate(at(i)),
            Mutation::Insert(i, b) => {
                let k = at(i);
                bytes.splice(k..k, b.iter().copied());
            }
            Mutation::Delete(i, len) if n > 0 => {
                let k = at(i);
                bytes.drain(k..(k + len).min(n));
            }
            Mutation::Duplicate(i, len) if n > 0 => {
                let k = at(i);
                let chunk = bytes[k..(k + len).min(n)].to_vec();
                let e = k + chunk.len();
                bytes.splice(e..e, chunk);
            }
            _ => {}
        }
    }
}

/// Any single [`Mutation`].
pub fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<Index>(), any::<u8>()).prop_map(|(i, b)| Mutation::Set(i, b)),
        4 => (any::<Index>(), 0u8..8).prop_map(|(i, b)| Mutation::Flip(i, b)),
        1 => any::<Index>().prop_map(Mutation::Truncate),
        2 => (any::<Index>(), proptest::collection::vec(any::<u8>(), 1..16))
            .prop_map(|(i, b)| Mutation::Insert(i, b)),
        2 => (any::<Index>(), 1usize..64).prop_map(|(i, l)| Mutation::Delete(i, l)),
        1 => (any::<Index>(), 1usize..64).prop_map(|(i, l)| Mutation::Duplicate(i, l)),
    ]
}

/// `valid` with one to eight random [`Mutation`]s applied.
pub fn mutated(valid: Vec<u8>) -> impl Strategy<Value = Vec<u8>> {
    proptest::collection::vec(mutation(), 1..=8).prop_map(move |ms| {
        let mut b = valid.clone();
        for m in &ms {
            m.apply(&mut b);
        }
        b
    })
}

/// Random bytes, up to `max_len` of them.
pub fn bytes(max_len: usize) -> impl Strategy<Value = Vec<u8>> {
    proptest::collection::vec(any::<u8>(), 0..=max_len)
}

/// A fuzz input for a reader of `valid`'s format: random bytes (a quarter of the cases, up
/// to `max_random` of them) or `valid` mutated.
pub fn input(valid: Vec<u8>, max_random: usize) -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![1 => bytes(max_random), 3 => mutated(valid)]
}

/// Random text over `alphabet` (the characters a format uses), up to `max_len` characters.
pub fn text(alphabet: &'static str, max_len: usize) -> impl Strategy<Value = String> {
    let chars: Vec<char> = alphabet.chars().collect();
    proptest::collection::vec(proptest::sample::select(chars), 0..=max_len)
        .prop_map(|v| v.into_iter().collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;

    #[test]
    fn mutations_change_and_never_panic_on_short_strings() {
        let mut runner = TestRunner::deterministic();
        let mut changed = 0;
        for _ in 0..2000 {
            let valid = b"abc,def\n1,2\n".to_vec();
            let m = mutated(valid.clone())
                .new_tree(&mut runner)
                .unwrap()
                .current();
            changed += usize::from(m != valid);
            for len in 0..3 {
                let mut short = vec![7u8; len];
                mutation()
                    .new_tree(&mut runner)
                    .unwrap()
                    .current()
                    .apply(&mut short);
            }
        }
        assert!(
            changed > 1800,
            "only {changed} of 2000 mutated strings differ"
        );
    }
}

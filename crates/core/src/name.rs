//! Names the rule language can write: object and zone ids, task names.
//!
//! One rule for every reader, so a scene `check` accepts is a scene every command can use: a
//! name is what the rule language writes as a constant — an ASCII lower-case letter, then ASCII
//! letters, digits or `_` — and at most [`MAX_NAME_LEN`] characters.
//!
//! ```
//! use mimesis_core::name::{check_name, NameProblem};
//! assert!(check_name("red_bin").is_ok());
//! assert_eq!(check_name("my cup"), Err(NameProblem::Char { ch: ' ', at: 2 }));
//! assert_eq!(check_name("Cup"), Err(NameProblem::Start('C')));
//! ```

/// The longest name, in characters (a file name `NAME.rules` stays well inside every file
/// system's limit).
pub const MAX_NAME_LEN: usize = 64;

/// Why a text is not a name, as a value (see [`check_name`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum NameProblem {
    /// The text is empty.
    #[error("a name cannot be empty")]
    Empty,
    /// The text is longer than [`MAX_NAME_LEN`] characters.
    #[error("{len} characters: a name has at most {max}", max = MAX_NAME_LEN)]
    TooLong {
        /// Its length in characters.
        len: usize,
    },
    /// The first character is not an ASCII lower-case letter (the rule language reads an
    /// upper-case start as a variable, a digit as a number).
    #[error("it starts with {0:?}: a name starts with a lower-case letter a-z")]
    Start(char),
    /// A character that is not an ASCII letter, digit or `_`.
    #[error("{ch:?} at character {at}: a name holds only letters a-z A-Z, digits and '_'")]
    Char {
        /// The character.
        ch: char,
        /// Its 0-based index in characters.
        at: usize,
    },
}

/// Checks that `text` is a name the rule language can write (see the module docs).
pub fn check_name(text: &str) -> Result<(), NameProblem> {
    let len = text.chars().count();
    if len > MAX_NAME_LEN {
        return Err(NameProblem::TooLong { len });
    }
    let mut chars = text.chars();
    match chars.next() {
        None => return Err(NameProblem::Empty),
        Some(c) if !c.is_ascii_lowercase() => return Err(NameProblem::Start(c)),
        Some(_) => {}
    }
    match chars.enumerate().find(|(_, c)| !(c.is_ascii_alphanumeric() || *c == '_')) {
        Some((i, ch)) => Err(NameProblem::Char { ch, at: i + 1 }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn each_problem_is_named() {
        assert_eq!(check_name(""), Err(NameProblem::Empty));
        assert_eq!(check_name("42o1"), Err(NameProblem::Start('4')));
        assert_eq!(check_name("tasse_café"), Err(NameProblem::Char { ch: 'é', at: 9 }));
        let long = "a".repeat(MAX_NAME_LEN + 1);
        assert_eq!(check_name(&long), Err(NameProblem::TooLong { len: MAX_NAME_LEN + 1 }));
        assert!(check_name(&"a".repeat(MAX_NAME_LEN)).is_ok());
        assert!(check_name("o1").is_ok());
        assert!(check_name("inBox_2").is_ok());
    }

    proptest! {
        #[test]
        fn accepted_names_are_exactly_the_languages_constants(s in "\\PC{0,70}") {
            let ok = s.chars().count() <= MAX_NAME_LEN
                && s.chars().next().is_some_and(|c| c.is_ascii_lowercase())
                && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
            prop_assert_eq!(check_name(&s).is_ok(), ok);
        }
    }
}

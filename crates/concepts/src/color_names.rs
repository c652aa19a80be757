//! Colours as people name them: the examples the default kb learns the basic colour terms
//! the world's palette lacks from.
//!
//! The data is the xkcd colour survey's list of the 947 colour names people used most, each
//! with the sRGB colour they named so (`data/xkcd_colors.tsv`, CC0; origin in
//! `data/SOURCES.md`). Of Berlin & Kay's eleven basic colour terms ([`BASIC_TERMS`]) the
//! world draws objects of eight; grey, pink and brown ([`PEOPLE_TERMS`]) are learned from
//! the survey instead, so that a grey coin, a pink lighter or a brown sweet in a photo gets
//! the name a person gives it.
//!
//! A survey name is an example of a term when its last word is the term and no other word
//! names another basic term: `dark grey` and `dusty pink` are, `blue grey` and `purplish
//! pink` (colours on the border between two terms) are not.

use mimesis_core::scene::{Hsv, Pose, SceneObject, Shape};

use super::objects::LabelledObject;

/// Berlin & Kay's eleven basic colour terms (grey spelt the British way, as the kb names it).
pub const BASIC_TERMS: [&str; 11] = [
    "black", "white", "red", "green", "yellow", "blue", "brown", "purple", "pink", "orange", "grey",
];

/// The basic terms the default kb learns from people's names (the world has no objects of
/// these colours).
pub const PEOPLE_TERMS: [&str; 3] = ["grey", "pink", "brown"];

/// The survey: one `name<TAB>#rrggbb` per line.
const SURVEY: &str = include_str!("../data/xkcd_colors.tsv");

/// One named colour of the survey.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedColor {
    /// The name people gave it (lower case, words separated by single spaces).
    pub name: String,
    /// Its sRGB colour, each channel in `[0, 1]`.
    pub rgb: [f64; 3],
}

/// The survey's named colours, in the file's order. Lines that are not `name<TAB>#rrggbb`
/// are left out (the embedded file has none: a unit test checks all 947 are read).
pub fn survey() -> Vec<NamedColor> {
    SURVEY.lines().filter_map(parse_line).collect()
}

fn parse_line(line: &str) -> Option<NamedColor> {
    let (name, hex) = line.split_once('\t')?;
    let hex = hex.trim().strip_prefix('#')?;
    if hex.len() != 6 || name.trim().is_empty() {
        return None;
    }
    let channel = |i: usize| -> Option<f64> {
        Some(f64::from(u8::from_str_radix(hex.get(i..i + 2)?, 16).ok()?) / 255.0)
    };
    Some(NamedColor { name: name.trim().to_string(), rgb: [channel(0)?, channel(2)?, channel(4)?] })
}

/// The basic term a word of a colour name stands for: the term itself or a form of it
/// (`greyish`, `gray`, `purpley`, `bluish`, `reddish`, `orangey`).
pub fn term_of_word(word: &str) -> Option<&'static str> {
    const STEMS: [(&str, &[&str]); 11] = [
        ("black", &["black"]),
        ("white", &["white"]),
        ("red", &["red"]),
        ("green", &["green"]),
        ("yellow", &["yellow"]),
        ("blue", &["blue", "bluish", "bluey", "bluy"]),
        ("brown", &["brown"]),
        ("purple", &["purpl"]),
        ("pink", &["pink"]),
        ("orange", &["orang"]),
        ("grey", &["grey", "gray"]),
    ];
    STEMS.iter().find(|(_, stems)| stems.iter().any(|s| word.starts_with(s))).map(|(t, _)| *t)
}

/// Whether a survey name is an example of the basic term `term`: its last word is the term
/// (`grey` or `gray` for grey) and no other word names another basic term.
pub fn is_example_of(name: &str, term: &str) -> bool {
    let words: Vec<&str> = name.split_whitespace().collect();
    let Some((last, rest)) = words.split_last() else { return false };
    let exact = *last == term || (term == "grey" && *last == "gray");
    exact && rest.iter().all(|w| term_of_word(w).map_or(true, |t| t == term))
}

/// The survey's examples of each of `terms`, as objects labelled in the colour domain only
/// (their shape is unlabelled, so shape concepts never see them; it is set to a unit circle
/// only because an object has one). Ids are `<prefix><n>`, in the survey's order.
pub fn people_named_objects(terms: &[&str], id_prefix: &str) -> Vec<LabelledObject> {
    let mut out = Vec::new();
    for c in survey() {
        let Some(term) = terms.iter().find(|t| is_example_of(&c.name, t)) else { continue };
        out.push(LabelledObject {
            object: SceneObject {
                id: format!("{id_prefix}{}", out.len() + 1),
                shape: Shape { a: 1.0, b: 1.0, m: 2.0 },
                pose: Pose { x: 0.0, y: 0.0, theta: 0.0 },
                color: Hsv::from_rgb(c.rgb),
            },
            color: Some(term.to_string()),
            shape: None,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_whole_survey_is_read() {
        let s = survey();
        assert_eq!(s.len(), 947);
        assert_eq!(s.len(), SURVEY.lines().count());
        let grey = s.iter().find(|c| c.name == "grey").unwrap();
        assert_eq!(grey.rgb, [146.0 / 255.0, 149.0 / 255.0, 145.0 / 255.0]);
    }

    #[test]
    fn examples_are_the_term_with_no_other_term() {
        assert!(is_example_of("dark grey", "grey") && is_example_of("grey", "grey"));
        assert!(is_example_of("dusty pink", "pink") && is_example_of("dark brown", "brown"));
        assert!(!is_example_of("blue grey", "grey") && !is_example_of("purplish pink", "pink"));
        assert!(!is_example_of("greyish brown", "brown") && !is_example_of("pink", "brown"));
        assert!(is_example_of("blush pink", "pink"), "blush names no colour term");
        assert!(!is_example_of("", "grey"));
        assert_eq!(parse_line("x\t#12345"), None);
        assert_eq!(parse_line("x\t#gg0000"), None);
    }

    #[test]
    fn people_named_objects_are_labelled_in_colour_only() {
        let o = people_named_objects(&PEOPLE_TERMS, "p");
        let count = |t: &str| o.iter().filter(|x| x.color.as_deref() == Some(t)).count();
        assert_eq!((count("grey"), count("pink"), count("brown")), (11, 42, 28));
        assert!(o.iter().all(|x| x.shape.is_none()));
        assert_eq!(o[0].object.id, "p1");
    }
}

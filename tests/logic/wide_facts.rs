//! The facts-file reader on wide rows (more than four columns: the engine's wide path):
//! random rows of 5 to 16 columns, as TSV and as CSV with a header, read back exactly through
//! a model (`mimesis run`'s output), and a row with a column missing refused at its line.

use mimesis::logic::model::Model;
use mimesis::logic::program::Program;
use mimesis::logic::situation::{NoConcepts, Situation};
use mimesis::logic::FactsError;
use proptest::prelude::*;

/// A field: a symbol or an integer (both read back as written).
fn field() -> impl Strategy<Value = String> {
    prop_oneof!["[a-z][a-z0-9_]{0,6}", (-1000i64..1000).prop_map(|i| i.to_string())]
}

fn rows() -> impl Strategy<Value = (usize, Vec<Vec<String>>)> {
    (5usize..=16).prop_flat_map(|n| {
        (Just(n), prop::collection::vec(prop::collection::vec(field(), n), 1..20))
    })
}

/// The program declaring `r/n` as input and output, and an output copy through a rule.
fn program(n: usize) -> Program {
    let vars: Vec<String> = (0..n).map(|i| format!("V{i}")).collect();
    let text = format!(
        ".decl r/{n}\n.input r\n.output r, copy\ncopy({v}) :- r({v}).\n",
        v = vars.join(", ")
    );
    Program::from_sources(&[("wide.rules".into(), text)]).unwrap()
}

/// The rows as `relation_tsv` writes them: sorted, numbers by value before symbols.
fn expected(rows: &[Vec<String>]) -> String {
    let key = |r: &Vec<String>| -> Vec<(u8, i64, String)> {
        r.iter()
            .map(|f| match f.parse::<i64>() {
                Ok(i) => (0, i, String::new()),
                Err(_) => (1, 0, f.clone()),
            })
            .collect()
    };
    let mut rs: Vec<&Vec<String>> = rows.iter().collect();
    rs.sort_by_key(|r| key(r));
    rs.dedup();
    rs.iter().map(|r| r.join("\t") + "\n").collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn wide_rows_read_back_exactly((n, rows) in rows(), csv in any::<bool>()) {
        let dir = tempfile::tempdir().unwrap();
        if csv {
            let header: Vec<String> = (0..n).map(|i| format!("c{i}")).collect();
            let mut text = header.join(",") + "\n";
            for r in &rows {
                text += &(r.join(",") + "\n");
            }
            std::fs::write(dir.path().join("r.csv"), text).unwrap();
        } else {
            let text: String = rows.iter().map(|r| r.join("\t") + "\n").collect();
            std::fs::write(dir.path().join("r.facts"), text).unwrap();
        }
        let mut prog = program(n);
        prog.load_facts(dir.path()).unwrap();
        let model = Model::build(&prog, &Situation::default(), &NoConcepts).unwrap();
        let want = expected(&rows);
        for name in ["r", "copy"] {
            let p = prog.pred_id(name).unwrap();
            prop_assert_eq!(model.relation_tsv(p), want.clone(), "{}", name);
        }
    }

    #[test]
    fn a_wide_row_short_of_a_column_is_refused_at_its_line((n, rows) in rows(), at in any::<prop::sample::Index>()) {
        let bad = at.index(rows.len());
        let text: String = rows
            .iter()
            .enumerate()
            .map(|(i, r)| if i == bad { r[1..].join("\t") } else { r.join("\t") } + "\n")
            .collect();
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("r.facts"), text).unwrap();
        let mut prog = program(n);
        match prog.load_facts(dir.path()) {
            Err(FactsError::Columns { line, expected, found, .. }) => {
                prop_assert_eq!((line, expected, found), (bad + 1, n, n - 1));
            }
            other => prop_assert!(false, "{:?}", other.map(|_| ())),
        }
    }
}

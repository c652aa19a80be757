//! The concepts, actions and kb commands end to end through the `mimesis` binary.

use std::path::Path;
use std::process::{Command, Output};

fn mimesis(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mimesis")).args(args).current_dir(dir).output().unwrap()
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("stdout is one JSON document")
}

#[test]
fn actions_train_and_classify_held_out_teachers() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    assert!(mimesis(&["actions", "sample", "--seeds", "1..20", "--out", "train.csv"], p)
        .status
        .success());
    assert!(mimesis(
        &["actions", "sample", "--seeds", "300..309", "--reps", "2", "--out", "test.csv"],
        p
    )
    .status
    .success());
    let t = json(&mimesis(
        &[
            "actions",
            "train",
            "--csv",
            "train.csv",
            "--kb",
            "kb",
            "--k",
            "6",
            "--plot",
            "as.png",
            "--json",
        ],
        p,
    ));
    assert_eq!(t["version"], 1);
    assert_eq!(t["k"], 6);
    assert_eq!(t["explained_variance"].as_array().unwrap().len(), 6);
    assert!(t["som"]["quantization_error"].as_f64().unwrap() > 0.0);
    assert!(std::fs::read(p.join("as.png")).unwrap().starts_with(b"\x89PNG"));
    let c =
        json(&mimesis(&["actions", "classify", "--csv", "test.csv", "--kb", "kb", "--json"], p));
    let keys: Vec<&String> = c.as_object().unwrap().keys().collect();
    assert_eq!(keys.len(), 3, "{keys:?}");
    assert_eq!(c["version"], 1);
    let preds = c["predictions"].as_array().unwrap();
    assert_eq!(preds.len(), 160);
    for pr in preds {
        let o = pr.as_object().unwrap();
        assert_eq!(o.len(), 4);
        assert!(o["demo"].is_string() && o["label"].is_string() && o["predicted"].is_string());
        assert!(o["typicality"].as_f64().unwrap() > 0.0);
    }
    assert!(c["accuracy"].as_f64().unwrap() >= 0.98, "{}", c["accuracy"]);
    let g = json(&mimesis(
        &[
            "actions",
            "generate",
            "--kb",
            "kb",
            "--primitive",
            "move_forward",
            "--from",
            "0.5,0.3,0",
            "--to",
            "0.52,0.5,-0.1",
            "--json",
        ],
        p,
    ));
    let path = g["path"].as_array().unwrap();
    let last = path.last().unwrap();
    assert!((last[1].as_f64().unwrap() - 0.5).abs() < 1e-9);
    // A trajectory CSV with other channels than the model's is bad input.
    std::fs::write(p.join("x.csv"), "label,demo,t,x\na,d,0,0\na,d,1,1\n").unwrap();
    assert_eq!(
        mimesis(&["actions", "classify", "--csv", "x.csv", "--kb", "kb"], p).status.code(),
        Some(2)
    );
}

#[test]
fn bad_trajectory_csvs_exit_2_naming_the_line_and_write_nothing() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    let cases: [(&str, &str); 7] = [
        ("label,demo,t,y\na,d,0,1\n", ":1:"),
        // A huge value would overflow the variances (linfa's eigen-solver then panicked).
        ("label,demo,t,x\na,d,0,1\na,d,1,2\nb,e,0,1\nb,e,1,1e300\n", ":5: column `x`: `1e300`"),
        ("label,demo,t,x,y\na,d,0,1,0\na,d,1e200,2,1\n", ":3: column `t`"),
        ("label,demo,t,x\na,d,0,1\na,d,1,abc\n", ":3:"),
        ("label,demo,t,x\na,d,0,1\na,e,0,1\na,e,1,2\n", ":2:"),
        ("label,demo,t,x\na,d,0,1\na,d,1,NaN\n", ":3:"),
        ("label,demo,t,x,y\na,d,0,1,1\na,d,2,1,1\na,d,1,1,1\n", ":4:"),
    ];
    for (text, line) in cases {
        std::fs::write(p.join("bad.csv"), text).unwrap();
        let o = mimesis(&["actions", "train", "--motions", "bad.csv", "--kb", "kb"], p);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{text:?}: {err}");
        assert!(err.contains(&format!("bad.csv{line}")), "{text:?}: {err}");
        assert!(!p.join("kb").exists());
    }
}

#[test]
fn perceptual_concepts_train_classify_list_show() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    assert!(mimesis(
        &["concepts", "sample", "--seed", "1", "--count", "400", "--out", "train.csv"],
        p
    )
    .status
    .success());
    assert!(mimesis(
        &["concepts", "sample", "--seed", "2", "--count", "400", "--out", "test.csv"],
        p
    )
    .status
    .success());
    assert!(mimesis(
        &["concepts", "sample", "--seed", "3", "--count", "200", "--untrained", "--out", "new.csv"],
        p
    )
    .status
    .success());
    let t = json(&mimesis(&["concepts", "train", "--csv", "train.csv", "--kb", "kb", "--json"], p));
    assert_eq!(t["domains"].as_array().unwrap().len(), 2);
    let c =
        json(&mimesis(&["concepts", "classify", "--csv", "test.csv", "--kb", "kb", "--json"], p));
    assert!(c["accuracy"]["color"].as_f64().unwrap() >= 0.99);
    assert!(c["accuracy"]["shape"].as_f64().unwrap() >= 0.99);
    let u =
        json(&mimesis(&["concepts", "classify", "--csv", "new.csv", "--kb", "kb", "--json"], p));
    let unknown = u["predictions"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|x| x["color"]["predicted"] == "unknown")
        .count();
    assert!(unknown >= 198, "{unknown} of 200 untrained colours unknown");
    // Without labels: k-means, named by the labels afterwards.
    let k = json(&mimesis(
        &["concepts", "train", "--csv", "train.csv", "--kb", "kb2", "--clusters", "8", "--json"],
        p,
    ));
    assert!(k["domains"][0]["concepts"].as_array().unwrap().iter().any(|n| n == "red"));
    let l = json(&mimesis(&["concepts", "list", "--kb", "kb", "--json"], p));
    assert_eq!(l["domains"][0]["concepts"].as_array().unwrap().len(), 8);
    let s = json(&mimesis(&["concepts", "show", "red", "--kb", "kb"], p));
    assert_eq!(s["domain"], "color");
    assert_eq!(s["regions"][0]["members"].as_array().unwrap().len(), 50);
    assert_eq!(mimesis(&["concepts", "show", "cyan", "--kb", "kb"], p).status.code(), Some(2));
    // Bad objects: the line is named, exit 2, nothing written.
    std::fs::write(p.join("bad.csv"), "id,color,a,b,m,h,s,v\no1,red,0.04,0.03,4,400,0.5,0.5\n")
        .unwrap();
    let o = mimesis(&["concepts", "train", "--csv", "bad.csv", "--kb", "kb3"], p);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("bad.csv:2:"));
    assert!(!p.join("kb3").exists());
    // A scene JSON classifies too.
    std::fs::write(
        p.join("scene.json"),
        r#"{"objects":[{"id":"o1","shape":{"a":0.04,"b":0.039,"m":6.0},"pose":{"x":0.3,"y":0.2,"theta":0.5},"color":{"h":55.0,"s":0.85,"v":0.9}}]}"#,
    )
    .unwrap();
    let sc = json(&mimesis(
        &["concepts", "classify", "--scene", "scene.json", "--kb", "kb", "--json"],
        p,
    ));
    assert_eq!(sc["predictions"][0]["color"]["predicted"], "yellow");
    assert_eq!(sc["predictions"][0]["shape"]["predicted"], "square");
}

#[test]
fn kb_build_reproduces_the_committed_kb() {
    let d = tempfile::tempdir().unwrap();
    let o = mimesis(&["kb", "build", "--seed", "1", "--kb", "kb", "--json"], d.path());
    let r = json(&o);
    assert_eq!(r["version"], 1);
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("kb");
    for f in ["concepts/color.json", "concepts/shape.json", "actions.json"] {
        let read = |p: &Path| -> serde_json::Value {
            serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
        };
        let (built, kept) = (read(&d.path().join("kb").join(f)), read(&committed.join(f)));
        if let Err(at) = same_up_to_rounding(&built, &kept, f) {
            panic!("{at}");
        }
    }
}

/// Equal JSON, numbers to 1e-9 relative: the SVD and the k-means run on matrix kernels that
/// the CPU's features choose, so the last bits differ from machine to machine.
fn same_up_to_rounding(
    a: &serde_json::Value,
    b: &serde_json::Value,
    at: &str,
) -> Result<(), String> {
    use serde_json::Value as V;
    match (a, b) {
        (V::Number(x), V::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            if (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1.0) {
                Ok(())
            } else {
                Err(format!("{at}: built {x}, committed {y}"))
            }
        }
        (V::Array(x), V::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .try_for_each(|(i, (u, v))| same_up_to_rounding(u, v, &format!("{at}[{i}]"))),
        (V::Object(x), V::Object(y)) if x.len() == y.len() => x.iter().try_for_each(|(k, u)| {
            let v = y.get(k).ok_or_else(|| format!("{at}: committed has no {k}"))?;
            same_up_to_rounding(u, v, &format!("{at}/{k}"))
        }),
        _ if a == b => Ok(()),
        _ => Err(format!("{at}: built {a}, committed {b}")),
    }
}

#[test]
fn the_command_line_definition_is_consistent() {
    use clap::CommandFactory;
    mimesis::cli::Cli::command().debug_assert();
}

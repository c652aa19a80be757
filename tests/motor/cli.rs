//! `mimesis ik` / `mimesis fk` end to end, through the real binary.

use std::process::Command;

fn mimesis(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mimesis")).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn batch_ik_solves_every_pose_and_reports_the_bad_ones() {
    let dir = tempfile::tempdir().unwrap();
    let (code, fk, _) = mimesis(&["fk", "0.3", "0.4", "-0.6", "0.5", "0.8", "-1.0", "--json"]);
    assert_eq!(code, 0);
    let fk: serde_json::Value = serde_json::from_str(&fk).unwrap();
    let t = fk["flange_in_base"]["T"].clone();
    let doc = serde_json::json!({"poses": [
        {"pose_index": 0, "T": t},
        {"pose_index": 7, "T": [[1,0,0,3],[0,1,0,0],[0,0,1,0],[0,0,0,1]]},
        {"pose_index": 9, "T": [[1,0,0,0],[0,1,0,0],[0,0,-1,0.5],[0,0,0,1]]}
    ]});
    let p = dir.path().join("poses.json");
    std::fs::write(&p, doc.to_string()).unwrap();
    let (code, out, _) = mimesis(&["ik", "--batch", p.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["version"], 1);
    let sols = v["solutions"].as_array().unwrap();
    assert_eq!(sols.iter().filter(|s| s["pose_index"] == 0).count(), 8);
    let want = [0.3, 0.4, -0.6, 0.5, 0.8, -1.0];
    assert!(sols.iter().any(|s| {
        s["within_limits"] == true
            && (0..6).all(|i| (s["q"][i].as_f64().unwrap() - want[i]).abs() < 1e-9)
    }));
    let errs = v["errors"].as_array().unwrap();
    assert_eq!(errs.len(), 2);
    assert_eq!(errs[0]["pose_index"], 7);
    assert!(errs[0]["error"].as_str().unwrap().contains("beyond the arm's reach"));
    assert!(errs[1]["error"].as_str().unwrap().contains("reflection"));
}

#[test]
fn unusable_files_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.json");
    std::fs::write(&p, "{\"poses\": [1, 2").unwrap();
    let (code, out, err) = mimesis(&["ik", "--batch", p.to_str().unwrap(), "--json"]);
    assert_eq!(code, 2);
    assert!(out.is_empty());
    assert!(err.contains("bad.json") && err.contains("line 1"), "{err}");
    let (code, _, err) = mimesis(&["ik", "--batch", "/nonexistent/poses.json"]);
    assert_eq!(code, 2);
    assert!(err.contains("/nonexistent/poses.json"));
    let r = dir.path().join("robot.json");
    std::fs::write(&r, mimesis::motor::robot::PUMA560_JSON.replace("\"a\": 0.4318", "\"a\": -1"))
        .unwrap();
    let (code, _, err) =
        mimesis(&["fk", "0", "0", "0", "0", "0", "0", "--robot", r.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("joints[1].a = -1"), "{err}");
}

#[test]
fn single_pose_and_fk_round_trip() {
    let (code, out, _) = mimesis(&["fk", "10", "20", "-30", "40", "50", "60", "--deg", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let xyz: Vec<String> = (0..3).map(|i| v["flange_in_base"]["xyz"][i].to_string()).collect();
    let rpy: Vec<String> = (0..3).map(|i| v["flange_in_base"]["rpy"][i].to_string()).collect();
    let mut args = vec!["ik", "--deg", "--json", "--near", "0", "0", "0", "0", "0", "0", "--pose"];
    args.extend(xyz.iter().map(String::as_str));
    args.extend(rpy.iter().map(String::as_str));
    let (code, out, err) = mimesis(&args);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let want = [10.0, 20.0, -30.0, 40.0, 50.0, 60.0];
    assert!(v["solutions"].as_array().unwrap().iter().any(|s| (0..6).all(|i| (s["q"][i]
        .as_f64()
        .unwrap()
        - want[i])
        .abs()
        < 1e-6)));
    assert!(v["nearest"]["q"].is_array());
    let (code, _, err) = mimesis(&["ik", "--pose", "5", "0", "0", "0", "0", "0"]);
    assert_eq!(code, 1);
    assert!(err.contains("out of reach"), "{err}");
    let (code, _, _) = mimesis(&["ik"]);
    assert_eq!(code, 2);
}

#[test]
fn urdf_arms_fk_batch_then_ik_batch_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    for (robot, q) in [
        ("ur5e", vec![0.3, -1.2, 1.4, -0.5, 0.9, 0.2]),
        ("panda", vec![0.2, -0.4, 0.1, -2.0, 0.3, 1.8, 0.5]),
    ] {
        let configs = dir.path().join(format!("{robot}-configs.json"));
        std::fs::write(&configs, serde_json::json!({"configurations": [q.clone()]}).to_string())
            .unwrap();
        let (code, out, err) =
            mimesis(&["fk", "--robot", robot, "--batch", configs.to_str().unwrap(), "--json"]);
        assert_eq!(code, 0, "{err}");
        let fk: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(fk["version"], 1);
        let t = fk["poses"][0]["T"].clone();
        let poses = dir.path().join(format!("{robot}-poses.json"));
        let doc = serde_json::json!({"poses": [{"pose_index": 0, "T": t},
            {"pose_index": 1, "T": [[1,0,0,4],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]});
        std::fs::write(&poses, doc.to_string()).unwrap();
        let (code, out, err) =
            mimesis(&["ik", "--robot", robot, "--batch", poses.to_str().unwrap(), "--json"]);
        assert_eq!(code, 0, "{err}");
        let ik: serde_json::Value = serde_json::from_str(&out).unwrap();
        let sols = ik["solutions"].as_array().unwrap();
        assert!(!sols.is_empty() && sols.len() <= 8, "{robot}: {}", sols.len());
        assert!(sols.iter().all(|s| s["q"].as_array().unwrap().len() == q.len()));
        assert!(ik["errors"][0]["error"].as_str().unwrap().contains("out of reach"));
        // The single-pose form with the same matrix.
        let m: Vec<String> = t
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|r| r.as_array().unwrap().iter().map(|v| v.to_string()))
            .collect();
        let mut args = vec!["ik", "--robot", robot, "--json", "--matrix"];
        args.extend(m.iter().map(String::as_str));
        let (code, out, err) = mimesis(&args);
        assert_eq!(code, 0, "{err}");
        let single: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert!(!single["solutions"].as_array().unwrap().is_empty());
    }
}

#[test]
fn urdf_bad_input_exits_2_naming_file_and_element() {
    let dir = tempfile::tempdir().unwrap();
    let (code, _, err) =
        mimesis(&["fk", "--robot", "ur5e", "--tip", "hand", "0", "0", "0", "0", "0", "0"]);
    assert_eq!(code, 2);
    assert!(err.contains("no link 'hand' for --tip") && err.contains("wrist_3_link"), "{err}");
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/kb/robots/ur5e.urdf"))
        .unwrap();
    let bad = [
        (
            "loop.urdf",
            text.replace("<child link=\"tool0\"/>", "<child link=\"base_link\"/>"),
            "do not form a tree",
        ),
        (
            "type.urdf",
            text.replace("type=\"revolute\"", "type=\"helical\""),
            "\"helical\" is not supported",
        ),
        (
            "axis.urdf",
            text.replacen("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 0 0\"/>", 1),
            "no direction",
        ),
        ("nan.urdf", text.replace("-0.425 0 0", "-0.425 NaN 0"), "elbow_joint"),
    ];
    for (name, body, expect) in bad {
        let p = dir.path().join(name);
        std::fs::write(&p, body).unwrap();
        let (code, _, err) =
            mimesis(&["fk", "--robot", p.to_str().unwrap(), "0", "0", "0", "0", "0", "0"]);
        assert_eq!(code, 2, "{name}: {err}");
        assert!(err.contains(name) && err.contains(expect), "{name}: {err}");
    }
    // A moving joint without <axis> turns about the specification's default x, and is said.
    let q = ["0.3", "-1.2", "0.9", "0.4", "1.1", "-0.5"];
    let fk = |name: &str, body: String| {
        let p = dir.path().join(name);
        std::fs::write(&p, body).unwrap();
        let mut args = vec!["fk", "--robot", p.to_str().unwrap()];
        args.extend(q);
        let (code, out, err) = mimesis(&args);
        assert_eq!(code, 0, "{name}: {err}");
        (out, err)
    };
    let (defaulted, warned) = fk("no_axis.urdf", text.replacen("<axis xyz=\"0 0 1\"/>", "", 1));
    let (explicit, quiet) =
        fk("x_axis.urdf", text.replacen("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"1 0 0\"/>", 1));
    assert_eq!(defaulted, explicit);
    assert!(warned.contains("no_axis.urdf:") && warned.contains("has no <axis>"), "{warned}");
    assert!(!quiet.contains("warning"), "{quiet}");
    let (code, _, err) = mimesis(&["fk", "--robot", "panda", "0", "0", "0"]);
    assert_eq!(code, 2);
    assert!(err.contains("3 values given; the arm has 7 joints"), "{err}");
    let (code, _, err) = mimesis(&["fk", "--robot", "kuka", "0"]);
    assert_eq!(code, 2);
    assert!(err.contains("no robot 'kuka'"), "{err}");
}

#[test]
fn a_placed_urdf_arm_says_which_table_poses_it_cannot_reach() {
    let mount = ["--mount", "0.6", "-0.15", "0", "0", "0", "1.5707963"];
    let mut near = vec!["ik", "--robot", "ur5e", "--table", "0.3", "0.2", "0.1", "0", "--json"];
    near.extend(mount);
    let (code, out, err) = mimesis(&near);
    assert_eq!(code, 0, "{err}");
    let doc: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(doc["method"], "parallel");
    assert_eq!(doc["solutions"].as_array().unwrap().len(), 8);
    let mut far = vec!["ik", "--robot", "panda", "--table", "1.2", "0.8", "0", "0"];
    far.extend(mount);
    let (code, _, err) = mimesis(&far);
    assert_eq!(code, 1);
    assert!(err.contains("out of reach") && err.contains("beyond the chain's reach"), "{err}");
    let (code, _, err) = mimesis(&["ik", "--robot", "ur5e", "--table", "0.3", "0.2", "0.1", "0"]);
    assert_eq!(code, 2);
    assert!(err.contains("needs --mount"), "{err}");
}

#[test]
fn a_non_finite_pose_is_named_by_the_value_given() {
    for (args, name) in [
        (["0.4", "0.1", "0.5", "nan", "0", "0"], "ROLL = NaN"),
        (["0.4", "inf", "0.5", "0", "0", "0"], "Y = inf"),
    ] {
        let mut a = vec!["ik", "--pose"];
        a.extend(args);
        let (code, _, err) = mimesis(&a);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains(name) && !err.contains("T[3]"), "{err}");
    }
    let (code, _, err) = mimesis(&[
        "ik", "--matrix", "1", "0", "0", "nan", "0", "1", "0", "0", "0", "0", "1", "0.5", "0", "0",
        "0", "1",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("T[0][3]"), "{err}");
}

/// `mimesis reach`: the UR5e at its mount points down everywhere; far from the table nowhere
/// (exit 1); the map's figure is written; bad flags exit 2.
#[test]
fn reach_maps_where_an_arm_points_down() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("maps/ur5e.png");
    let png_arg = png.display().to_string();
    let (code, out, err) = mimesis(&["reach", "--robot", "ur5e", "--json", "--plot", &png_arg]);
    assert_eq!(code, 0, "{err}");
    let doc: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!((doc["columns"].as_u64(), doc["rows"].as_u64()), (Some(24), Some(16)));
    assert_eq!(doc["cells"].as_array().unwrap().len(), 384);
    assert_eq!((doc["coverage"].as_f64(), doc["object_band"].as_f64()), (Some(1.0), Some(1.0)));
    assert_eq!(doc["tried"], 384 * 3 * 6);
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
    // Upright at the table's left end: the far end is out of reach, the near end is not (but
    // right over the base, where the UR5e cannot point down within d4 of its first axis).
    let (code, out, err) = mimesis(&[
        "reach", "--robot", "ur5e", "--mount", "-0.1", "0.4", "0", "0", "0", "0", "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let doc: serde_json::Value = serde_json::from_str(&out).unwrap();
    let cells: Vec<f64> =
        doc["cells"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let coverage = doc["coverage"].as_f64().unwrap();
    assert!(coverage > 0.2 && coverage < 0.9, "{coverage}");
    let row = 8 * 24;
    assert!(
        cells[row] == 0.0 && cells[row + 5] == 1.0 && cells[row + 23] == 0.0,
        "{:?}",
        &cells[row..row + 24]
    );
    let (code, out, _) =
        mimesis(&["reach", "--robot", "ur5e", "--mount", "5", "5", "0", "0", "0", "0"]);
    assert_eq!(code, 1);
    assert!(out.contains("0 of 6912 poses"), "{out}");
    for (args, needle) in [
        (vec!["--robot", "ur5e", "--mount", "0", "0", "nan", "0", "0", "0"], "--mount"),
        (vec!["--robot", "kuka"], "no robot 'kuka'"),
    ] {
        let mut a = vec!["reach"];
        a.extend(args);
        let (code, _, err) = mimesis(&a);
        assert_eq!(code, 2, "{a:?}: {err}");
        assert!(err.contains(needle), "{err}");
    }
}

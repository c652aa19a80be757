//! Every writer of a knowledge base holds its write lock (`KB/.lock`), so none can undo
//! another's update: each command below waits while the lock is held, and goes on when it is
//! released.

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Starts `args` while this test holds the kb's lock; checks it is still waiting (and `before`
/// still holds) after a while, releases the lock, and checks it then ends with exit 0.
fn waits_for_the_lock(kb: &std::path::Path, args: &[&str], before: impl Fn() -> bool) {
    let lock = mimesis::kb::lock(kb).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_mimesis"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while started.elapsed() < Duration::from_millis(1500) {
        assert!(child.try_wait().unwrap().is_none(), "{args:?} ended while the lock was held");
        std::thread::sleep(Duration::from_millis(100));
    }
    assert!(before(), "{args:?} wrote while the lock was held");
    drop(lock);
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn forget_and_training_wait_for_the_kb_lock() {
    let kb = super::support::fresh_kb();
    let k = kb.path().to_str().unwrap().to_string();
    let task = kb.path().join("tasks/mine.rules");
    std::fs::create_dir_all(task.parent().unwrap()).unwrap();
    std::fs::write(&task, "task mine(X) :- object(X) => reach(X).\n").unwrap();
    waits_for_the_lock(kb.path(), &["kb", "forget", "mine", "--kb", &k], || task.is_file());
    assert!(!task.exists());

    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("m.csv");
    let st = Command::new(env!("CARGO_BIN_EXE_mimesis"))
        .args(["world", "motions", "--seeds", "1..3", "--out", csv.to_str().unwrap()])
        .status()
        .unwrap();
    assert!(st.success());
    let actions = kb.path().join("actions.json");
    let old = std::fs::read(&actions).unwrap();
    waits_for_the_lock(
        kb.path(),
        &["actions", "train", "--csv", csv.to_str().unwrap(), "--kb", &k],
        || std::fs::read(&actions).unwrap() == old,
    );
    assert_ne!(std::fs::read(&actions).unwrap(), old);
}

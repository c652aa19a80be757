//! Foreign and broken files: one clear error from mimesis, and nothing else on stderr (no
//! library's own log lines before it).

use std::process::Command;

fn stderr_of(dir: &std::path::Path, args: &[&str]) -> (i32, String) {
    let out =
        Command::new(env!("CARGO_BIN_EXE_mimesis")).args(args).current_dir(dir).output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn a_broken_video_gets_one_error_and_no_library_noise() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    let (code, err) =
        stderr_of(p, &["world", "demo", "--task", "place_next_to", "--seed", "1", "--out", "d"]);
    assert_eq!(code, 0, "{err}");
    let bytes = std::fs::read(p.join("d/demo.avi")).unwrap();
    std::fs::write(p.join("cut.avi"), &bytes[..bytes.len() / 3]).unwrap();
    // Bytes that are no container at all: FFmpeg refuses them and the other backends are tried.
    let noise: Vec<u8> =
        (0..50_000u32).map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8).collect();
    std::fs::write(p.join("noise.avi"), noise).unwrap();
    for (file, says) in [("cut.avi", "truncated"), ("noise.avi", "cannot open it as a video")] {
        let (code, err) =
            stderr_of(p, &["observe", file, "--calib", "d/calibration.json", "--json"]);
        assert_eq!(code, 2, "{file}: {err}");
        assert!(err.contains(file) && err.contains(says), "{file}: {err}");
        for line in err.lines().filter(|l| !l.trim().is_empty()) {
            assert!(
                line.starts_with("error:") || line.starts_with("warning:"),
                "{file}: a line that is not mimesis's own: {line:?}\n{err}"
            );
        }
    }
}

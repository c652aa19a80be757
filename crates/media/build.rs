//! Builds `shim/media.cpp` into a shared object linked against OpenCV's videoio and
//! imgcodecs, which `src/lib.rs` embeds and loads on first use (see there for why).

use std::path::PathBuf;
use std::process::Command;

fn pkg_config(args: &[&str]) -> String {
    let out = Command::new("pkg-config")
        .args(args)
        .arg("opencv4")
        .output()
        .expect("pkg-config runs (install pkg-config and libopencv-dev: `make deps`)");
    assert!(
        out.status.success(),
        "pkg-config does not find opencv4: {} (install libopencv-dev: `make deps`)",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("pkg-config prints UTF-8").trim().to_string()
}

fn main() {
    println!("cargo:rerun-if-changed=shim/media.cpp");
    println!("cargo:rerun-if-changed=build.rs");
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let so = out.join("libmimesis_media.so");
    let compiler = cc::Build::new().cpp(true).get_compiler();
    let cflags = pkg_config(&["--cflags"]);
    let libdir = pkg_config(&["--variable=libdir"]);
    let mut cmd = compiler.to_command();
    cmd.args(["-std=c++14", "-O2", "-fPIC", "-shared", "-Wall"])
        .args(cflags.split_whitespace())
        .arg("shim/media.cpp")
        .arg("-o")
        .arg(&so)
        .arg(format!("-L{libdir}"))
        .args(["-lopencv_videoio", "-lopencv_imgcodecs", "-lopencv_core"]);
    let status = cmd.status().expect("the C++ compiler runs");
    assert!(status.success(), "building the media shim failed: {cmd:?}");
}

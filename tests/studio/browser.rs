//! The page in a real browser: Debian's headless Chromium driven over WebDriver (chromedriver,
//! spoken to with the suite's own small HTTP client). It loads the page, types a rule with a
//! typo and sees the diagnostic underlined, asks a task and sees the binding's objects marked,
//! clicks a symbol and sees its region drawn, and finds no error in the browser's console.
//! Screenshots of each step are kept in `TARGET/studio-screenshots/`.
//!
//! `make test` installs `chromium` and `chromium-driver`. Without them the test fails and says
//! so; only a developer's explicit `MIMESIS_NO_BROWSER=1` (never under CI) skips it, loudly.

use std::net::{SocketAddr, TcpListener};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use base64::Engine;
use serde_json::{json, Value};

use super::client::{request, Fixture};

const CHROMIUM: &str = "/usr/bin/chromium";
const CHROMEDRIVER: &str = "/usr/bin/chromedriver";

/// chromedriver, stopped (by its own pid) when dropped.
struct Driver {
    child: Child,
    addr: SocketAddr,
    session: String,
}

impl Drop for Driver {
    fn drop(&mut self) {
        let _ = request(self.addr, "DELETE", &format!("/session/{}", self.session), b"");
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Driver {
    fn start(profile: &Path) -> Driver {
        let port = TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
        let child = Command::new(CHROMEDRIVER)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("chromedriver starts");
        let addr: SocketAddr = format!("127.0.0.1:{port}").parse().unwrap();
        let t = Instant::now();
        while std::net::TcpStream::connect(addr).is_err() {
            assert!(t.elapsed() < Duration::from_secs(20), "chromedriver did not listen");
            std::thread::sleep(Duration::from_millis(50));
        }
        let mut d = Driver { child, addr, session: String::new() };
        let caps = json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:loggingPrefs": {"browser": "ALL"},
            "goog:chromeOptions": {"binary": CHROMIUM, "args": [
                "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                "--disable-background-networking", "--disable-component-update", "--disable-sync",
                "--disable-dev-shm-usage", "--window-size=1400,1300",
                format!("--user-data-dir={}", profile.display()),
            ]},
        }}});
        let v = d.call("POST", "/session", Some(caps));
        d.session = v["sessionId"].as_str().expect("a session").to_string();
        d
    }

    /// One WebDriver command: its `value`, or a panic with the driver's error.
    fn call(&self, method: &str, path: &str, body: Option<Value>) -> Value {
        let body = body.map(|b| b.to_string()).unwrap_or_default();
        let r = request(self.addr, method, path, body.as_bytes());
        let v = r.json();
        assert_eq!(r.status, 200, "{method} {path}: {v}");
        v["value"].clone()
    }

    fn s(&self, rest: &str) -> String {
        format!("/session/{}{rest}", self.session)
    }

    fn script(&self, js: &str, args: Value) -> Value {
        self.call("POST", &self.s("/execute/sync"), Some(json!({"script": js, "args": args})))
    }

    fn element(&self, css: &str) -> String {
        let v = self.call(
            "POST",
            &self.s("/element"),
            Some(json!({"using": "css selector", "value": css})),
        );
        v.as_object().and_then(|o| o.values().next()).and_then(|x| x.as_str()).unwrap().to_string()
    }

    fn click(&self, css: &str) {
        let e = self.element(css);
        self.call("POST", &self.s(&format!("/element/{e}/click")), Some(json!({})));
    }

    fn type_into(&self, css: &str, text: &str) {
        let e = self.element(css);
        self.call("POST", &self.s(&format!("/element/{e}/value")), Some(json!({"text": text})));
    }

    /// Waits until the script returns something truthy; returns it.
    fn wait(&self, what: &str, js: &str) -> Value {
        let t = Instant::now();
        loop {
            let v = self.script(js, json!([]));
            if !(v.is_null() || v == json!(false) || v == json!(0) || v == json!("")) {
                return v;
            }
            assert!(t.elapsed() < Duration::from_secs(30), "timed out waiting for {what}");
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    fn screenshot(&self, dir: &Path, name: &str) {
        let v = self.call("GET", &self.s("/screenshot"), None);
        let png = base64::engine::general_purpose::STANDARD.decode(v.as_str().unwrap()).unwrap();
        std::fs::write(dir.join(format!("{name}.png")), png).unwrap();
    }

    fn console(&self) -> Vec<Value> {
        let v = self.call("POST", &self.s("/se/log"), Some(json!({"type": "browser"})));
        v.as_array().cloned().unwrap_or_default()
    }
}

/// Where screenshots go: `TARGET/studio-screenshots/`.
fn screenshot_dir() -> PathBuf {
    let target = option_env!("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| super::support::root().join("target"));
    let d = target.join("studio-screenshots");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Whether the browser is there; fails (never skips silently) when it should be.
fn browser_present() -> bool {
    let present = Path::new(CHROMIUM).exists() && Path::new(CHROMEDRIVER).exists();
    if present {
        return true;
    }
    let opted_out = std::env::var("MIMESIS_NO_BROWSER").is_ok_and(|v| v == "1");
    if opted_out && std::env::var("CI").is_err() {
        eprintln!("SKIPPED the studio's browser test: MIMESIS_NO_BROWSER=1 and no {CHROMIUM}");
        return false;
    }
    panic!(
        "the studio's browser test needs {CHROMIUM} and {CHROMEDRIVER}: `make deps` installs \
         Debian's chromium and chromium-driver (set MIMESIS_NO_BROWSER=1 to skip it outside CI)"
    );
}

#[test]
fn the_page_in_a_real_browser() {
    if !browser_present() {
        return;
    }
    let f = Fixture::new();
    let shots = screenshot_dir();
    let profile = tempfile::tempdir().unwrap();
    let d = Driver::start(profile.path());
    let url = format!("http://{}/", f.addr);

    // Load: the page, its assets and the first simulated scene.
    let t = Instant::now();
    d.call("POST", &d.s("/url"), Some(json!({"url": url})));
    d.wait("the page to be ready", "return document.body.dataset.ready === '1';");
    let ready = t.elapsed();
    let load_ms = d.script(
        "const n = performance.getEntriesByType('navigation')[0]; return n.loadEventEnd - n.startTime;",
        json!([]),
    );
    eprintln!(
        "studio page: load event {load_ms} ms, ready with its first scene in {:.0} ms",
        ready.as_secs_f64() * 1000.0
    );
    let objects =
        d.script("return document.querySelectorAll('#scene polygon.obj').length;", json!([]));
    assert_eq!(objects, json!(4), "the seed-7 scene's four objects outlined");
    let labels: Vec<String> = serde_json::from_value(d.script(
        "return [...document.querySelectorAll('#scene text.label')].map(t => t.textContent);",
        json!([]),
    ))
    .unwrap();
    for o in ["o1", "o2", "o3", "o4"] {
        assert!(labels.iter().any(|l| l == o), "{o} labelled: {labels:?}");
    }
    d.screenshot(&shots, "1-loaded");

    // Rules: type a task with a typo at the end of the file; the diagnostic appears with its
    // span underlined.
    d.click("#text");
    d.script("const t = document.getElementById('text'); t.selectionStart = t.selectionEnd = t.value.length;", json!([]));
    d.type_into("#text", "\ntask take_it(X) :- yelow(X) => reach(X), grasp(X).\n");
    let diag = d.wait(
        "the typo's diagnostic",
        "const li = [...document.querySelectorAll('#diagnostics li')].find(l => l.textContent.includes('yelow')); return li ? li.textContent : null;",
    );
    assert!(diag.as_str().unwrap().contains("unknown predicate"), "{diag}");
    let underlined = d.wait(
        "the underline",
        "const e = document.querySelector('#backdrop .err'); return e ? e.textContent : null;",
    );
    assert_eq!(underlined, json!("yelow"));
    d.screenshot(&shots, "2-diagnostic");
    // Saving is refused: nothing is written.
    let before = std::fs::read_to_string(f.rules().join("library.rules")).unwrap();
    d.click("#save");
    d.wait("the refusal", "return document.getElementById('status').className === 'error';");
    assert_eq!(std::fs::read_to_string(f.rules().join("library.rules")).unwrap(), before);

    // Ask: pick the task; the best binding's objects are marked on the image.
    d.click("#task-pick option[value='place_next_to']");
    let best = d.wait(
        "the binding marked",
        "const b = [...document.querySelectorAll('#scene polygon.obj.best')].map(p => p.dataset.object).sort(); return b.length ? b : null;",
    );
    assert_eq!(best, json!(["o1", "o2"]), "Obj=o1 and Ref=o2 marked");
    d.screenshot(&shots, "3-binding");

    // Grounding: click the symbol `yellow` of the binding; its region is drawn with the
    // object's point inside it.
    d.click("#answer .sym[data-symbol='yellow']");
    d.wait("the region", "return document.querySelector('#space').dataset.symbol === 'yellow' && document.querySelector('#space path.region') !== null;");
    let inside = d.script(
        "return [...document.querySelectorAll('#space circle.pt.in')].map(c => c.dataset.object);",
        json!([]),
    );
    assert_eq!(inside, json!(["o1"]), "o1 is the yellow object");
    let info = d.script("return document.getElementById('ground-info').textContent;", json!([]));
    assert!(info.as_str().unwrap().contains("color domain"), "{info}");
    // Clicking an object selects it on the image and in the space.
    d.click("#scene polygon[data-object='o1']");
    d.wait("o1 selected", "return document.querySelector('#scene polygon.obj.selected[data-object=\"o1\"]') !== null && document.querySelector('#space circle.pt.selected') !== null;");
    d.screenshot(&shots, "4-grounding");
    // A derived literal of the binding: its proof, down to the scene's facts.
    d.click("#answer .sym.derived[data-literal='graspable(o1)']");
    let proof = d.wait("the proof", "const li = document.querySelector('#proof li[data-how=\"derived\"]'); return li ? li.textContent : null;");
    assert!(proof.as_str().unwrap().starts_with("graspable(o1)"), "{proof}");
    d.screenshot(&shots, "4b-proof");

    // A task that cannot be done: the failing literal is highlighted in its rule, the closest
    // objects marked.
    d.script("document.getElementById('query').value = '';", json!([]));
    d.type_into("#query", "put_in_zone(X, Z)\u{E007}");
    let failing = d.wait(
        "the failing literal",
        "const e = document.querySelector('#backdrop .fail'); return e ? e.textContent : null;",
    );
    let answer = d.script("return document.getElementById('answer').textContent;", json!([]));
    assert!(answer.as_str().unwrap().contains("cannot do it here"), "{answer}");
    assert!(failing.as_str().unwrap().contains('('), "a literal: {failing}");
    d.screenshot(&shots, "5-cannot");

    // A relation, not a task: its tuples, each a fact whose proof a click shows.
    d.script("document.getElementById('query').value = '';", json!([]));
    d.type_into("#query", "graspable(X)\u{E007}");
    let first = d.wait(
        "the tuples",
        "const s = document.querySelector('#answer .binding .sym.derived'); return s ? s.dataset.literal : null;",
    );
    let first = first.as_str().unwrap().to_string();
    assert!(first.starts_with("graspable(o"), "{first}");
    let answer = d.script("return document.getElementById('answer').textContent;", json!([]));
    assert!(answer.as_str().unwrap().contains("tuple"), "{answer}");
    d.click("#answer .binding .sym.derived");
    d.wait(
        "the tuple's proof",
        &format!("const h = document.querySelector('#proof h3'); return h && h.textContent === 'proof of {first}' && document.querySelector('#proof li[data-how=\"derived\"]') !== null ? true : null;"),
    );
    d.screenshot(&shots, "6-relation");

    let errors: Vec<Value> = d.console().into_iter().filter(|e| e["level"] == "SEVERE").collect();
    assert!(errors.is_empty(), "console errors: {errors:?}");
    eprintln!("screenshots: {}", shots.display());
}

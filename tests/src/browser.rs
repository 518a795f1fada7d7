//! Driving the project's web pages in Debian's chromium (headless_chrome over
//! the DevTools protocol), for the viewer's and the design page's browser tests.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use headless_chrome::Tab;
use serde_json::Value;

/// Debian's chromium, or a loud failure naming `who` needs it: the browser
/// tests are never skipped.
pub fn chromium(who: &str) -> PathBuf {
    for p in ["/usr/bin/chromium", "/usr/bin/chromium-browser"] {
        if Path::new(p).exists() {
            return PathBuf::from(p);
        }
    }
    panic!(
        "chromium not found (/usr/bin/chromium): {who} needs it. \
         Install it with `apt-get update && apt-get install -y chromium` (.ci/run does)."
    );
}

/// Evaluates `expr` in the page (awaited, JSON-stringified there) and parses it.
pub fn js(tab: &Tab, expr: &str) -> Value {
    let wrapped = format!("(async () => JSON.stringify(await ({expr})))()");
    let r = tab
        .evaluate(&wrapped, true)
        .unwrap_or_else(|e| panic!("{expr}: {e}"));
    let text = r
        .value
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_else(|| "null".into());
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{expr}: {e}: {text}"))
}

/// Polls the page's state (`state_expr`, an object with an `error` field)
/// every 200 ms until `ok` holds; fails on a page error, or after `secs` with
/// the last state as `show` prints it.
pub fn poll_state(
    tab: &Tab,
    state_expr: &str,
    secs: u64,
    what: &str,
    ok: impl Fn(&Value) -> bool,
    show: impl Fn(&Value) -> String,
) -> Value {
    let start = Instant::now();
    loop {
        let s = js(tab, state_expr);
        assert!(
            s["error"].is_null(),
            "the page reports an error: {}",
            show(&s)
        );
        if ok(&s) {
            return s;
        }
        assert!(
            start.elapsed() < Duration::from_secs(secs),
            "timed out after {secs} s waiting for {what}; last state {}",
            show(&s)
        );
        std::thread::sleep(Duration::from_millis(200));
    }
}

/// Headless chromium as the browser tests run it: software WebGL, no sandbox
/// (containers), a fresh profile under the scratch directory `chromium-{tag}`,
/// a window of `window` pixels, closed after `idle` without a command, and,
/// `offline`, every network request sent to a closed port.
pub fn launch(
    who: &str,
    tag: &str,
    window: (u32, u32),
    idle: Duration,
    offline: bool,
) -> headless_chrome::Browser {
    let flags = [
        "--disable-quic",
        "--disable-component-update",
        "--enable-unsafe-swiftshader",
        "--use-angle=swiftshader",
    ];
    let args: Vec<&std::ffi::OsStr> = flags.iter().map(std::ffi::OsStr::new).collect();
    let options = headless_chrome::LaunchOptions::default_builder()
        .path(Some(chromium(who)))
        .headless(true)
        .sandbox(false)
        .enable_gpu(false)
        .window_size(Some(window))
        .user_data_dir(Some(crate::scratch_dir(&format!("chromium-{tag}"))))
        .idle_browser_timeout(idle)
        .proxy_server(offline.then_some("http://127.0.0.1:9"))
        .args(args)
        .build()
        .expect("launch options");
    headless_chrome::Browser::new(options).expect("chromium starts")
}

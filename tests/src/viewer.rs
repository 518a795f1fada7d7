//! `hoap-evo view` as a child process: started on a free loopback port,
//! asked for its JSON API, stopped with SIGINT (as Ctrl-C).

use std::io::{BufReader, Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Child, Command};
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::{hoap_evo, start_server};

/// The viewer process: [`Viewer::stop`] sends SIGINT (as Ctrl-C); dropped
/// while running, it is killed.
pub struct Viewer {
    pub child: Child,
    pub url: String,
    /// Kept open: the viewer must not write into a closed pipe.
    _stdout: BufReader<std::process::ChildStdout>,
}

impl Viewer {
    pub fn start(target: &Path) -> Viewer {
        Viewer::start_with(target, &[])
    }

    /// `hoap-evo view TARGET` with `extra` flags.
    pub fn start_with(target: &Path, extra: &[&str]) -> Viewer {
        let (child, url, stdout) = start_server(
            hoap_evo()
                .args(["view", "--no-open", "--port", "0"])
                .arg(target)
                .args(extra),
            "view",
        );
        Viewer {
            child,
            url,
            _stdout: stdout,
        }
    }

    /// Sends SIGINT and checks the viewer exits cleanly (status 0) within 10 s.
    pub fn stop(mut self) {
        interrupt(&mut self.child);
    }
}

pub fn interrupt(child: &mut Child) {
    let ok = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(ok.success());
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            assert_eq!(status.code(), Some(0), "the viewer stops cleanly on Ctrl-C");
            return;
        }
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "the viewer did not stop within 10 s of SIGINT"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

impl Drop for Viewer {
    fn drop(&mut self) {
        if self.child.try_wait().ok().flatten().is_none() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// GET `path` from the viewer at `url`; the JSON body.
pub fn api(url: &str, path: &str) -> Value {
    let addr = url.trim_start_matches("http://").trim_end_matches('/');
    let mut s = TcpStream::connect(addr).unwrap();
    write!(
        s,
        "GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut text = String::new();
    s.read_to_string(&mut text).unwrap();
    assert!(
        text.starts_with("HTTP/1.1 200"),
        "{path}: {}",
        &text[..text.len().min(300)]
    );
    let body = &text[text.find("\r\n\r\n").unwrap() + 4..];
    serde_json::from_str(body).unwrap()
}

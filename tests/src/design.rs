//! A `hoap-evo design` server for the tests: started in the background on a
//! free loopback port, spoken to over plain HTTP/1.1 (the same JSON API the
//! page uses), stopped with SIGINT or killed with SIGKILL.

use std::io::{BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::Child;
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::{hoap_evo, start_server};

/// A running design server.
pub struct DesignServer {
    pub child: Child,
    pub url: String,
    pub dir: PathBuf,
    _stdout: BufReader<std::process::ChildStdout>,
}

/// An HTTP answer: status code and body (JSON, or `Value::Null`).
#[derive(Debug, Clone)]
pub struct Answer {
    pub status: u16,
    pub body: Value,
    pub text: String,
}

impl DesignServer {
    /// `hoap-evo design --no-open --port 0 ARGS...`, serving design `dir`.
    pub fn start(dir: &Path, args: &[&str]) -> DesignServer {
        let (child, url, stdout) = start_server(
            hoap_evo()
                .args(["design", "--no-open", "--port", "0"])
                .args(args),
            "design",
        );
        DesignServer {
            child,
            url,
            dir: dir.to_path_buf(),
            _stdout: stdout,
        }
    }

    /// A new design in `dir` with `seed` and `population`.
    pub fn new_design(dir: &Path, seed: u64, population: usize) -> DesignServer {
        let (s, p) = (seed.to_string(), population.to_string());
        let d = dir.display().to_string();
        DesignServer::start(dir, &["--out", &d, "--seed", &s, "--population", &p])
    }

    /// `--resume dir`.
    pub fn resume(dir: &Path) -> DesignServer {
        let d = dir.display().to_string();
        DesignServer::start(dir, &["--resume", &d])
    }

    /// The server's `host:port`.
    pub fn addr(&self) -> String {
        self.url
            .trim_start_matches("http://")
            .trim_end_matches('/')
            .to_string()
    }

    /// One request; `body` with its content type.
    pub fn request(&self, method: &str, path: &str, body: Option<(&str, &[u8])>) -> Answer {
        self.request_with(method, path, &[], body)
    }

    /// One request with extra `headers`; a `Host` among them replaces the
    /// server's own address.
    pub fn request_with(
        &self,
        method: &str,
        path: &str,
        headers: &[(&str, &str)],
        body: Option<(&str, &[u8])>,
    ) -> Answer {
        let addr = self.addr();
        let mut s = TcpStream::connect(&addr).expect("connects");
        s.set_read_timeout(Some(Duration::from_secs(300))).unwrap();
        let host = headers
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case("host"))
            .map_or(addr.as_str(), |(_, v)| *v);
        let mut head = format!("{method} {path} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n");
        for (k, v) in headers
            .iter()
            .filter(|(k, _)| !k.eq_ignore_ascii_case("host"))
        {
            head.push_str(&format!("{k}: {v}\r\n"));
        }
        if let Some((ct, b)) = body {
            head.push_str(&format!(
                "Content-Type: {ct}\r\nContent-Length: {}\r\n",
                b.len()
            ));
        }
        head.push_str("\r\n");
        s.write_all(head.as_bytes()).unwrap();
        if let Some((_, b)) = body {
            s.write_all(b).unwrap();
        }
        let mut raw = Vec::new();
        s.read_to_end(&mut raw).unwrap();
        let text = String::from_utf8_lossy(&raw).to_string();
        let status: u16 = text
            .split_whitespace()
            .nth(1)
            .and_then(|c| c.parse().ok())
            .unwrap_or_else(|| panic!("{path}: no status in {:?}", &text[..text.len().min(200)]));
        let body_text = text
            .find("\r\n\r\n")
            .map_or(String::new(), |i| text[i + 4..].to_string());
        let body = serde_json::from_str(&body_text).unwrap_or(Value::Null);
        Answer {
            status,
            body,
            text: body_text,
        }
    }

    /// `GET /api/design`, which must answer 200.
    pub fn state(&self) -> Value {
        let a = self.request("GET", "/api/design", None);
        assert_eq!(a.status, 200, "GET /api/design: {}", a.text);
        a.body
    }

    /// `POST /api/design/{action}` with a JSON body.
    pub fn post(&self, action: &str, body: &Value) -> Answer {
        let text = body.to_string();
        self.request(
            "POST",
            &format!("/api/design/{action}"),
            Some(("application/json", text.as_bytes())),
        )
    }

    /// `post`, which must answer 200.
    pub fn ok(&self, action: &str, body: &Value) -> Value {
        let a = self.post(action, body);
        assert_eq!(a.status, 200, "POST {action} {body}: {}", a.text);
        a.body
    }

    /// SIGKILL, and waits for the process to be gone.
    pub fn kill9(mut self) {
        self.child.kill().expect("SIGKILL");
        self.child.wait().unwrap();
    }

    /// SIGINT (Ctrl-C); the server must exit 0 within 10 s.
    pub fn stop(mut self) {
        crate::signal(self.child.id(), "-INT");
        let start = Instant::now();
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                assert_eq!(
                    status.code(),
                    Some(0),
                    "the design server stops cleanly on Ctrl-C"
                );
                return;
            }
            assert!(
                start.elapsed() < Duration::from_secs(10),
                "the design server did not stop within 10 s of SIGINT"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

impl Drop for DesignServer {
    fn drop(&mut self) {
        if self.child.try_wait().ok().flatten().is_none() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// The genes of every candidate of the current generation.
pub fn candidate_genes(state: &Value) -> Vec<Vec<f64>> {
    state["open"]["candidates"]
        .as_array()
        .expect("an open keyframe")
        .iter()
        .map(|c| {
            c["genes"]
                .as_array()
                .unwrap()
                .iter()
                .map(|g| g.as_f64().unwrap())
                .collect()
        })
        .collect()
}

/// The first place where two JSON values differ (a path and both values), if any.
pub fn first_difference(a: &Value, b: &Value) -> Option<String> {
    fn walk(a: &Value, b: &Value, path: &str) -> Option<String> {
        match (a, b) {
            (Value::Object(x), Value::Object(y)) => {
                let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
                keys.sort();
                keys.dedup();
                keys.into_iter().find_map(|k| match (x.get(k), y.get(k)) {
                    (Some(p), Some(q)) => walk(p, q, &format!("{path}.{k}")),
                    (p, q) => Some(format!("{path}.{k}: {p:?} vs {q:?}")),
                })
            }
            (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
                .iter()
                .zip(y)
                .enumerate()
                .find_map(|(i, (p, q))| walk(p, q, &format!("{path}[{i}]"))),
            _ if a == b => None,
            _ => {
                let short = |v: &Value| v.to_string().chars().take(200).collect::<String>();
                Some(format!("{path}: {} vs {}", short(a), short(b)))
            }
        }
    }
    walk(a, b, "")
}

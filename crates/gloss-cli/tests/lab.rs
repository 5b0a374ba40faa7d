//! `gloss lab`: the server hands out the page and its WebAssembly module
//! with the right types, refuses what it does not have, and serves a
//! `--web` folder first. The page itself is tested in Chromium by
//! scripts/browser-test (tests/browser/check-lab.mjs).

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};

const GLOSS: &str = env!("CARGO_BIN_EXE_gloss");

/// A running `gloss lab` on a free port, stopped when dropped.
struct Lab {
    child: Child,
    addr: String,
}

impl Drop for Lab {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Starts the lab, or `None` (with a SKIPPED line; an error under CI)
/// when this gloss was built without the WebAssembly module.
fn start(extra: &[&str]) -> Option<Lab> {
    let mut child = Command::new(GLOSS)
        .args(["lab", "--port", "0"])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    if line.is_empty() {
        let mut err = String::new();
        child
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut err)
            .unwrap();
        let status = child.wait().unwrap();
        assert!(!status.success(), "no URL and no failure");
        assert!(err.starts_with("error: "), "{err}");
        if err.contains("built without the browser lab") {
            let msg = format!("SKIPPED: the lab tests because {}", err.trim());
            if std::env::var("CI").as_deref() == Ok("true") {
                panic!("{msg} (CI must build the lab)");
            }
            println!("{msg}");
            return None;
        }
        panic!("gloss lab failed: {err}");
    }
    let url = line
        .trim()
        .strip_prefix("gloss lab: http://")
        .and_then(|r| r.split('/').next())
        .unwrap_or_else(|| panic!("no URL in {line:?}"))
        .to_string();
    Some(Lab { child, addr: url })
}

/// A raw HTTP/1.0 exchange: (status, headers lower-cased, body).
fn fetch(addr: &str, method: &str, path: &str) -> (u16, String, Vec<u8>) {
    let mut s = TcpStream::connect(addr).unwrap();
    write!(s, "{method} {path} HTTP/1.0\r\nHost: {addr}\r\n\r\n").unwrap();
    let mut all = Vec::new();
    s.read_to_end(&mut all).unwrap();
    let split = all.windows(4).position(|w| w == b"\r\n\r\n").unwrap();
    let head = String::from_utf8_lossy(&all[..split]).to_ascii_lowercase();
    let status = head.split(' ').nth(1).unwrap().parse().unwrap();
    (status, head, all[split + 4..].to_vec())
}

#[test]
fn the_lab_serves_its_page_and_module_and_nothing_else() {
    let Some(lab) = start(&[]) else { return };
    assert!(lab.addr.starts_with("127.0.0.1:"), "{}", lab.addr);
    let (status, head, body) = fetch(&lab.addr, "GET", "/");
    assert_eq!(status, 200);
    assert!(head.contains("content-type: text/html"), "{head}");
    let page = String::from_utf8(body).unwrap();
    assert!(page.contains("<canvas id=\"view\""), "{page}");
    let (status, head, body) = fetch(&lab.addr, "GET", "/pkg/gloss_web_bg.wasm");
    assert_eq!(status, 200);
    assert!(head.contains("content-type: application/wasm"), "{head}");
    assert_eq!(&body[..4], b"\0asm");
    let (status, head, _) = fetch(&lab.addr, "GET", "/pkg/gloss_web.js?v=1");
    assert_eq!(status, 200);
    assert!(head.contains("content-type: text/javascript"), "{head}");
    assert!(head.contains("content-security-policy"), "{head}");
    let (status, _, body) = fetch(&lab.addr, "GET", "/nothing.html");
    assert_eq!(status, 404);
    assert!(String::from_utf8_lossy(&body).contains("/nothing.html"));
    let (status, head, _) = fetch(&lab.addr, "POST", "/");
    assert_eq!(status, 405);
    assert!(head.contains("allow: get, head"), "{head}");
    let (status, _, body) = fetch(&lab.addr, "HEAD", "/index.html");
    assert_eq!(status, 200);
    assert!(body.is_empty());
}

#[test]
fn a_web_folder_comes_first_but_never_lets_a_path_out() {
    let dir = std::env::temp_dir().join(format!("gloss-lab-web-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("index.html"), "<!doctype html><title>mine</title>").unwrap();
    let Some(lab) = start(&["--web", dir.to_str().unwrap()]) else {
        return;
    };
    let (status, _, body) = fetch(&lab.addr, "GET", "/");
    assert_eq!(status, 200);
    assert_eq!(body, b"<!doctype html><title>mine</title>");
    // What the folder lacks comes from the binary.
    let (status, _, body) = fetch(&lab.addr, "GET", "/pkg/gloss_web_bg.wasm");
    assert_eq!(status, 200);
    assert_eq!(&body[..4], b"\0asm");
    // No way out of the folder.
    std::fs::write(dir.parent().unwrap().join("gloss-lab-secret.txt"), "secret").unwrap();
    let escape = format!("/../{}", "gloss-lab-secret.txt");
    let (status, _, _) = fetch(&lab.addr, "GET", &escape);
    assert_eq!(status, 404);
    let (status, _, _) = fetch(&lab.addr, "GET", "/%2e%2e/gloss-lab-secret.txt");
    assert_eq!(status, 404);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_port_in_use_is_an_error_naming_it() {
    let Some(lab) = start(&[]) else { return };
    let port = lab.addr.rsplit(':').next().unwrap();
    let out = Command::new(GLOSS)
        .args(["lab", "--port", port])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.starts_with(&format!(
            "error: gloss lab: cannot listen on 127.0.0.1:{port}"
        )),
        "{err}"
    );
}

#[test]
fn idle_connections_and_bursts_never_hold_up_an_answer() {
    let Some(lab) = start(&[]) else { return };
    // Sockets a browser opens ahead and leaves idle (tiny_http's pool once
    // left the page's requests waiting behind such).
    let idle: Vec<TcpStream> = (0..12)
        .map(|_| TcpStream::connect(&lab.addr).unwrap())
        .collect();
    let (status, _, _) = fetch(&lab.addr, "GET", "/index.html");
    assert_eq!(status, 200);
    // A burst of concurrent fetches, as a page's module imports.
    let threads: Vec<_> = (0..24)
        .map(|_| {
            let addr = lab.addr.clone();
            std::thread::spawn(move || fetch(&addr, "GET", "/pkg/gloss_web.js").0)
        })
        .collect();
    for t in threads {
        assert_eq!(t.join().unwrap(), 200);
    }
    drop(idle);
    // A request head that never ends is refused, not read forever.
    let mut s = TcpStream::connect(&lab.addr).unwrap();
    write!(s, "GET / HTTP/1.0\r\nX-Long: {}", "a".repeat(20000)).unwrap();
    let mut all = Vec::new();
    let _ = s.read_to_end(&mut all);
    assert!(
        String::from_utf8_lossy(&all).starts_with("HTTP/1.1 431"),
        "{}",
        String::from_utf8_lossy(&all)
    );
    // Garbage is a 400.
    let mut s = TcpStream::connect(&lab.addr).unwrap();
    s.write_all(b"\x00\x01\x02 nonsense\r\n\r\n").unwrap();
    let mut all = Vec::new();
    let _ = s.read_to_end(&mut all);
    assert!(
        String::from_utf8_lossy(&all).starts_with("HTTP/1.1 400"),
        "{}",
        String::from_utf8_lossy(&all)
    );
}

//! `gloss lab`: serves the browser lab (docs/lab.md) on this machine: the
//! page of `web/` and the library compiled to WebAssembly, both built into
//! the binary by `build.rs`, from a small static server bound to 127.0.0.1
//! unless told otherwise: a thread per connection (at most 64), one
//! request each (parsed by httparse), answered and closed. Every render happens in the
//! reader's browser; the server only hands out files.

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

use clap::Args;
use gloss::{Error, Result};

mod files {
    include!(concat!(env!("OUT_DIR"), "/lab_files.rs"));
}

#[derive(Args, Debug)]
pub struct LabArgs {
    /// The port to listen on; 0 lets the system choose a free one (the URL printed says
    /// which).
    #[arg(long, value_name = "N", default_value_t = 8700)]
    pub port: u16,
    /// The address to listen on. The default serves this machine only; 0.0.0.0 serves the
    /// network too (the lab has no login: anyone who can reach the port can use it).
    #[arg(long, value_name = "ADDR", default_value = "127.0.0.1")]
    pub host: String,
    /// Serve the page's files from this folder first (for working on the page without
    /// rebuilding; files it lacks, such as the WebAssembly module, come from the binary).
    #[arg(long, value_name = "DIR")]
    pub web: Option<PathBuf>,
}

/// The lab's file at URL `path` ("" is the page), with its content type.
pub fn embedded(path: &str) -> Option<(&'static str, &'static [u8])> {
    let path = if path.is_empty() { "index.html" } else { path };
    files::FILES
        .iter()
        .find(|f| f.0 == path)
        .map(|f| (f.1, f.2))
}

/// Why the binary has no WebAssembly module, if it has none.
pub fn missing() -> Option<&'static str> {
    files::MISSING
}

pub fn run(a: LabArgs) -> Result<()> {
    if let Some(why) = missing() {
        return Err(failure(
            "gloss lab",
            format!(
                "this gloss was built without the browser lab's WebAssembly module: {why} \
                 (docs/lab.md, \"How the lab is built\")"
            ),
        ));
    }
    let address = format!("{}:{}", a.host, a.port);
    let listener = TcpListener::bind(&address).map_err(|e| {
        failure(
            &format!("gloss lab: cannot listen on {address}"),
            e.to_string(),
        )
    })?;
    let url = match listener.local_addr() {
        Ok(addr) => format!("http://{addr}/"),
        Err(_) => format!("http://{address}/"),
    };
    println!("gloss lab: {url} (Ctrl-C stops it)");
    let _ = std::io::stdout().flush();
    let web: Option<Arc<Path>> = a.web.map(|p| Arc::from(p.as_path()));
    let open = Arc::new(AtomicUsize::new(0));
    for stream in listener.incoming() {
        let Ok(stream) = stream else { continue };
        // One thread per connection, each answering one request: a browser's
        // burst of a dozen module fetches (or a socket it opens ahead and
        // leaves idle) never waits behind another connection.
        if open.fetch_add(1, Ordering::AcqRel) >= MAX_CONNECTIONS {
            open.fetch_sub(1, Ordering::AcqRel);
            let _ = text(503, "the lab is busy: too many connections\n").write_to(stream, false);
            continue;
        }
        let (web, open) = (web.clone(), open.clone());
        std::thread::spawn(move || {
            // A reader who closed the tab mid-answer is no error of the lab's.
            let _ = serve(stream, web.as_deref());
            open.fetch_sub(1, Ordering::AcqRel);
        });
    }
    Ok(())
}

/// An error printed as `WHAT: MESSAGE`.
fn failure(what: &str, message: String) -> Error {
    Error::Io {
        path: PathBuf::from(what),
        source: std::io::Error::other(message),
    }
}

/// Connections served at once; more wait for an answer of 503.
const MAX_CONNECTIONS: usize = 64;
/// The longest request head read (request line and headers).
const MAX_HEAD: usize = 16 << 10;
/// How long a connection may take to send its request.
const READ_TIMEOUT: Duration = Duration::from_secs(10);

/// Reads one request from `stream` (httparse), answers it and closes.
fn serve(mut stream: TcpStream, web: Option<&Path>) -> std::io::Result<()> {
    stream.set_read_timeout(Some(READ_TIMEOUT))?;
    let mut head = Vec::with_capacity(1024);
    let mut chunk = [0u8; 2048];
    loop {
        let n = stream.read(&mut chunk)?;
        if n == 0 {
            return Ok(());
        }
        head.extend_from_slice(&chunk[..n]);
        let mut headers = [httparse::EMPTY_HEADER; 64];
        let mut request = httparse::Request::new(&mut headers);
        match request.parse(&head) {
            Ok(httparse::Status::Complete(_)) => {
                let method = request.method.unwrap_or("");
                let answer = respond(method, request.path.unwrap_or("/"), web);
                return answer.write_to(stream, method == "HEAD");
            }
            Ok(httparse::Status::Partial) if head.len() <= MAX_HEAD => continue,
            Ok(httparse::Status::Partial) => {
                return text(431, "request head too large\n").write_to(stream, false);
            }
            Err(e) => return text(400, &format!("bad request: {e}\n")).write_to(stream, false),
        }
    }
}

/// An answer: status, headers, body.
struct Response {
    status: u16,
    headers: Vec<(&'static str, String)>,
    body: Vec<u8>,
}

impl Response {
    fn with_header(mut self, name: &'static str, value: &str) -> Response {
        self.headers.push((name, value.to_string()));
        self
    }

    /// Writes the answer (without its body for HEAD) and closes.
    fn write_to(self, mut stream: TcpStream, head_only: bool) -> std::io::Result<()> {
        let reason = match self.status {
            200 => "OK",
            400 => "Bad Request",
            404 => "Not Found",
            405 => "Method Not Allowed",
            431 => "Request Header Fields Too Large",
            _ => "Service Unavailable",
        };
        let mut out = format!(
            "HTTP/1.1 {} {reason}\r\nContent-Length: {}\r\nConnection: close\r\n",
            self.status,
            self.body.len()
        );
        for (name, value) in &self.headers {
            out.push_str(&format!("{name}: {value}\r\n"));
        }
        out.push_str("\r\n");
        stream.write_all(out.as_bytes())?;
        if !head_only {
            stream.write_all(&self.body)?;
        }
        stream.flush()
    }
}

/// The answer to `method path`: the file, 404 for a path the lab does not
/// have, 405 for anything but GET and HEAD.
fn respond(method: &str, url: &str, web: Option<&Path>) -> Response {
    if !matches!(method, "GET" | "HEAD") {
        return text(405, "only GET and HEAD\n").with_header("Allow", "GET, HEAD");
    }
    let path = url.split(['?', '#']).next().unwrap_or("");
    let path = path.trim_start_matches('/');
    let file =
        from_folder(web, path).or_else(|| embedded(path).map(|(ty, bytes)| (ty, bytes.to_vec())));
    let Some((ty, bytes)) = file else {
        return text(404, &format!("no such file in the lab: /{path}\n"));
    };
    Response {
        status: 200,
        headers: Vec::new(),
        body: bytes,
    }
    .with_header("Content-Type", ty)
    // The page and its module change with the binary: never a stale copy.
    .with_header("Cache-Control", "no-store")
    .with_header("X-Content-Type-Options", "nosniff")
    .with_header(
        "Content-Security-Policy",
        "default-src 'self'; script-src 'self' 'wasm-unsafe-eval'; \
         style-src 'self' 'unsafe-inline'; img-src 'self' blob: data:; \
         worker-src 'self'; connect-src 'self'",
    )
}

/// `path` from the folder given with `--web`: only plain relative paths
/// (no `..`, no absolute path) of files that are there.
fn from_folder(web: Option<&Path>, path: &str) -> Option<(&'static str, Vec<u8>)> {
    let dir = web?;
    let path = if path.is_empty() { "index.html" } else { path };
    let relative = Path::new(path);
    if relative
        .components()
        .any(|c| !matches!(c, std::path::Component::Normal(_)))
    {
        return None;
    }
    let bytes = std::fs::read(dir.join(relative)).ok()?;
    let ty = embedded(path).map_or_else(|| content_type(path), |(ty, _)| ty);
    Some((ty, bytes))
}

/// The content type of a file the binary does not hold, by extension (the
/// build's table).
fn content_type(path: &str) -> &'static str {
    let ext = path.rsplit_once('.').map_or("", |(_, e)| e);
    files::TYPES
        .iter()
        .find(|t| t.0 == ext)
        .map_or("application/octet-stream", |t| t.1)
}

fn text(status: u16, body: &str) -> Response {
    Response {
        status,
        headers: Vec::new(),
        body: body.as_bytes().to_vec(),
    }
    .with_header("Content-Type", "text/plain; charset=utf-8")
}

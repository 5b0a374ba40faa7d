//! `gloss lab`: serves the browser lab (docs/lab.md) on this machine: the
//! page of `web/` and the library compiled to WebAssembly, both built into
//! the binary by `build.rs`, from a small static server (tiny_http) bound
//! to 127.0.0.1 unless told otherwise. Every render happens in the
//! reader's browser; the server only hands out files.

use std::path::{Path, PathBuf};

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
    let server = tiny_http::Server::http(&address).map_err(|e| {
        failure(
            &format!("gloss lab: cannot listen on {address}"),
            e.to_string(),
        )
    })?;
    let url = match server.server_addr() {
        tiny_http::ListenAddr::IP(addr) => format!("http://{addr}/"),
        #[allow(unreachable_patterns)]
        _ => format!("http://{address}/"),
    };
    println!("gloss lab: {url} (Ctrl-C stops it)");
    use std::io::Write as _;
    let _ = std::io::stdout().flush();
    for request in server.incoming_requests() {
        let response = respond(request.method(), request.url(), a.web.as_deref());
        // A reader who closed the tab mid-answer is no error of the lab's.
        let _ = request.respond(response);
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

type Response = tiny_http::Response<std::io::Cursor<Vec<u8>>>;

/// The answer to `method url`: the file, 404 for a path the lab does not
/// have, 405 for anything but GET and HEAD.
fn respond(method: &tiny_http::Method, url: &str, web: Option<&Path>) -> Response {
    use tiny_http::Method;
    if !matches!(method, Method::Get | Method::Head) {
        return text(405, "only GET and HEAD\n").with_header(header("Allow", "GET, HEAD"));
    }
    let path = url.split(['?', '#']).next().unwrap_or("");
    let path = path.trim_start_matches('/');
    let file =
        from_folder(web, path).or_else(|| embedded(path).map(|(ty, bytes)| (ty, bytes.to_vec())));
    let Some((ty, bytes)) = file else {
        return text(404, &format!("no such file in the lab: /{path}\n"));
    };
    tiny_http::Response::from_data(bytes)
        .with_header(header("Content-Type", ty))
        // The page and its module change with the binary: never a stale copy.
        .with_header(header("Cache-Control", "no-store"))
        // One answer per connection: tiny_http 0.12's pool can leave a new
        // connection waiting behind idle keep-alive ones (a page asking for
        // a dozen modules at once stalled on a fresh server).
        .with_header(header("Connection", "close"))
        .with_header(header("X-Content-Type-Options", "nosniff"))
        .with_header(header(
            "Content-Security-Policy",
            "default-src 'self'; script-src 'self' 'wasm-unsafe-eval'; \
             style-src 'self' 'unsafe-inline'; img-src 'self' blob: data:; \
             worker-src 'self'; connect-src 'self'",
        ))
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

/// The content type of a file the binary does not hold, by extension.
fn content_type(path: &str) -> &'static str {
    match path.rsplit('.').next() {
        Some("html") => "text/html; charset=utf-8",
        Some("css") => "text/css; charset=utf-8",
        Some("js" | "mjs") => "text/javascript; charset=utf-8",
        Some("wasm") => "application/wasm",
        Some("json") => "application/json",
        Some("svg") => "image/svg+xml",
        Some("png") => "image/png",
        _ => "application/octet-stream",
    }
}

fn text(status: u16, body: &str) -> Response {
    tiny_http::Response::from_data(body.as_bytes().to_vec())
        .with_status_code(status)
        .with_header(header("Content-Type", "text/plain; charset=utf-8"))
}

fn header(name: &str, value: &str) -> tiny_http::Header {
    tiny_http::Header::from_bytes(name.as_bytes(), value.as_bytes())
        .expect("the lab's headers are ASCII")
}

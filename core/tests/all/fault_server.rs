//! A static file server on 127.0.0.1 that misbehaves on purpose: per request it may reset the
//! connection mid-body, send a body shorter than its `Content-Length`, answer 503, stall, or
//! redirect, as a plan decides from the path and how often that request came before. It
//! answers `GET` (with single `Range`s) and `HEAD`, one request per connection.

#![allow(clippy::unwrap_used, reason = "test helpers: a panic is a failure")]

use std::collections::HashMap;
use std::io::{BufRead, BufReader, Write};
use std::net::{TcpListener, TcpStream};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// What the server does with one request.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Fault {
    /// Answers honestly.
    None,
    /// Sends the headers and a third of the body, then resets the connection (RST).
    Reset,
    /// Sends the headers and half the body, then closes the connection.
    Short,
    /// Answers 503 Service Unavailable.
    Unavailable,
    /// Reads the request and says nothing for the stall time, then closes.
    Stall,
    /// Redirects (307) to the same file under `/moved`, which is always answered honestly.
    Redirect,
    /// Answers 403 Forbidden (not among [`Fault::ALL`]: no retry heals it).
    Forbidden,
}

impl Fault {
    /// Every fault, `None` excluded.
    pub const ALL: [Self; 5] = [
        Self::Reset,
        Self::Short,
        Self::Unavailable,
        Self::Stall,
        Self::Redirect,
    ];
}

/// Decides the fault of a request: from its path (query excluded) and how many requests for
/// the same method, path and range came before it.
pub type Plan = dyn Fn(&str, u32) -> Fault + Send + Sync;

/// A running fault server.
pub struct FaultServer {
    /// `http://127.0.0.1:PORT`.
    pub url: String,
    /// Every request's path and the fault it met, in order of arrival.
    pub log: Arc<Mutex<Vec<(String, Fault)>>>,
}

impl FaultServer {
    /// How many requests met `fault`.
    pub fn count(&self, fault: Fault) -> usize {
        let log = self.log.lock().unwrap();
        log.iter().filter(|(_, f)| *f == fault).count()
    }
}

/// Serves `root` with faults from `plan`; a stall lasts `stall`.
pub fn serve_faulty(root: PathBuf, stall: Duration, plan: Box<Plan>) -> FaultServer {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}", listener.local_addr().unwrap());
    let log = Arc::new(Mutex::new(Vec::new()));
    let seen = Arc::new(Mutex::new(HashMap::<String, u32>::new()));
    let plan: Arc<Plan> = Arc::from(plan);
    let root = Arc::new(root);
    let server_log = Arc::clone(&log);
    let accept = move || {
        for stream in listener.incoming() {
            let Ok(stream) = stream else { continue };
            let (root, plan, log, seen) = (
                Arc::clone(&root),
                Arc::clone(&plan),
                Arc::clone(&server_log),
                Arc::clone(&seen),
            );
            std::thread::Builder::new()
                .name("fault-server-answer".into())
                .spawn(move || answer(stream, &root, stall, &*plan, &log, &seen))
                .unwrap();
        }
    };
    std::thread::Builder::new()
        .name("fault-server".into())
        .spawn(accept)
        .unwrap();
    FaultServer { url, log }
}

/// A request's method, path and `Range` header.
struct Request {
    method: String,
    path: String,
    range: Option<String>,
}

fn read_request(stream: &TcpStream) -> Option<Request> {
    let mut reader = BufReader::new(stream);
    let mut line = String::new();
    reader.read_line(&mut line).ok()?;
    let mut words = line.split_whitespace();
    let method = words.next()?.to_owned();
    let target = words.next()?;
    let path = target.split('?').next().unwrap_or(target).to_owned();
    let mut range = None;
    loop {
        let mut header = String::new();
        if reader.read_line(&mut header).ok()? == 0 || header.trim().is_empty() {
            break;
        }
        if let Some((name, value)) = header.split_once(':')
            && name.eq_ignore_ascii_case("range")
        {
            range = Some(value.trim().to_owned());
        }
    }
    Some(Request {
        method,
        path,
        range,
    })
}

/// The bytes `range` (`bytes=A-B`, `bytes=A-`, `bytes=-N`) names in a value of `size`.
fn span(range: &str, size: usize) -> Option<(usize, usize)> {
    let spec = range.strip_prefix("bytes=")?;
    let (a, b) = spec.split_once('-')?;
    if a.is_empty() {
        let n: usize = b.parse().ok()?;
        return (n <= size).then(|| (size - n, size));
    }
    let start: usize = a.parse().ok()?;
    let end = if b.is_empty() {
        size
    } else {
        b.parse::<usize>().ok()? + 1
    };
    (start <= end && end <= size).then_some((start, end))
}

fn answer(
    mut stream: TcpStream,
    root: &std::path::Path,
    stall: Duration,
    plan: &Plan,
    log: &Mutex<Vec<(String, Fault)>>,
    seen: &Mutex<HashMap<String, u32>>,
) {
    let Some(request) = read_request(&stream) else {
        return;
    };
    let moved = request.path.strip_prefix("/moved");
    let fault = if moved.is_some() {
        Fault::None
    } else {
        let key = format!("{} {} {:?}", request.method, request.path, request.range);
        let before = {
            let mut seen = seen.lock().unwrap();
            let n = seen.entry(key).or_insert(0);
            *n += 1;
            *n - 1
        };
        plan(&request.path, before)
    };
    log.lock().unwrap().push((request.path.clone(), fault));
    let path = moved.unwrap_or(&request.path);
    let file = root.join(path.trim_start_matches('/'));
    let body = std::fs::read(&file).ok().filter(|_| file.is_file());
    let head = |status: &str, length: usize, extra: &str| {
        format!("HTTP/1.1 {status}\r\nContent-Length: {length}\r\n{extra}Connection: close\r\n\r\n")
    };
    let _ = match fault {
        Fault::Unavailable => stream.write_all(head("503 Service Unavailable", 0, "").as_bytes()),
        Fault::Forbidden => stream.write_all(head("403 Forbidden", 0, "").as_bytes()),
        Fault::Stall => {
            std::thread::sleep(stall);
            Ok(())
        }
        Fault::Redirect => stream.write_all(
            head(
                "307 Temporary Redirect",
                0,
                &format!("Location: /moved{}\r\n", request.path),
            )
            .as_bytes(),
        ),
        Fault::None | Fault::Reset | Fault::Short => {
            let Some(body) = body else {
                let _ = stream.write_all(head("404 Not Found", 0, "").as_bytes());
                return;
            };
            let (status, part, extra) = if let Some(range) = request.range.as_deref() {
                let Some((a, b)) = span(range, body.len()) else {
                    let _ = stream.write_all(head("416 Range Not Satisfiable", 0, "").as_bytes());
                    return;
                };
                let extra = format!(
                    "Content-Range: bytes {a}-{}/{}\r\n",
                    b.max(1) - 1,
                    body.len()
                );
                ("206 Partial Content", &body[a..b], extra)
            } else {
                ("200 OK", &body[..], String::new())
            };
            let sent = match fault {
                Fault::Reset => part.len() / 3,
                Fault::Short => part.len() / 2,
                _ => part.len(),
            };
            let mut out = head(status, part.len(), &extra).into_bytes();
            if request.method != "HEAD" {
                out.extend_from_slice(&part[..sent]);
            }
            let written = stream.write_all(&out);
            if fault == Fault::Reset {
                // Linger 0: closing sends RST rather than FIN.
                let _ = socket2::SockRef::from(&stream).set_linger(Some(Duration::ZERO));
            }
            written
        }
    };
}

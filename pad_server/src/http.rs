//! The HTTP side: one request per connection, read with a time limit,
//! refused unless it carries the token and comes from no foreign page,
//! answered with the embedded page or upgraded to the WebSocket.
//!
//! A hand-rolled responder on `httparse` rather than an HTTP server crate:
//! the WebSocket needs the raw `TcpStream` (read timeouts to notice a
//! silent phone, a clone to close it from the server), which a boxed
//! upgraded stream does not give; and one page plus one upgrade is all
//! there is to serve.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::Duration;

use crate::token::same_token;

/// Longest request head accepted (a phone's headers are well under 2 KiB).
const MAX_HEAD_BYTES: usize = 16 * 1024;
/// A client has this long to send its request head.
pub const HEAD_TIMEOUT: Duration = Duration::from_secs(5);

/// A parsed request head.
#[derive(Debug, Default)]
pub struct Head {
    pub method: String,
    pub path: String,
    pub query: String,
    pub headers: Vec<(String, String)>,
    /// Bytes read past the head (the start of the first WebSocket frame).
    pub rest: Vec<u8>,
}

impl Head {
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
            .map(|(_, v)| v.as_str())
    }

    /// A query parameter's value (no percent-decoding: the token is hex).
    pub fn param(&self, name: &str) -> Option<&str> {
        self.query
            .split('&')
            .filter_map(|kv| kv.split_once('='))
            .find(|(k, _)| *k == name)
            .map(|(_, v)| v)
    }

    fn header_has(&self, name: &str, token: &str) -> bool {
        self.header(name).is_some_and(|v| {
            v.split(',')
                .any(|part| part.trim().eq_ignore_ascii_case(token))
        })
    }

    pub fn is_websocket_upgrade(&self) -> bool {
        self.header_has("upgrade", "websocket") && self.header_has("connection", "upgrade")
    }
}

/// Why a request head could not be read.
#[derive(Debug, thiserror::Error)]
pub enum HeadError {
    /// The connection failed or timed out.
    #[error("reading the request: {0}")]
    Io(#[from] std::io::Error),
    /// Not HTTP, or a head too large.
    #[error("malformed request: {0}")]
    Malformed(String),
}

/// Reads one request head from `stream`.
pub fn read_head(stream: &mut TcpStream) -> Result<Head, HeadError> {
    stream.set_read_timeout(Some(HEAD_TIMEOUT))?;
    let mut buf = Vec::with_capacity(1024);
    let mut chunk = [0u8; 2048];
    loop {
        let n = stream.read(&mut chunk)?;
        if n == 0 {
            return Err(HeadError::Malformed(
                "connection closed before the head".into(),
            ));
        }
        buf.extend_from_slice(&chunk[..n]);
        let mut headers = [httparse::EMPTY_HEADER; 64];
        let mut req = httparse::Request::new(&mut headers);
        match req.parse(&buf) {
            Ok(httparse::Status::Complete(len)) => {
                let target = req.path.unwrap_or("/");
                let (path, query) = target.split_once('?').unwrap_or((target, ""));
                return Ok(Head {
                    method: req.method.unwrap_or("").to_string(),
                    path: path.to_string(),
                    query: query.to_string(),
                    headers: req
                        .headers
                        .iter()
                        .map(|h| {
                            (
                                h.name.to_string(),
                                String::from_utf8_lossy(h.value).into_owned(),
                            )
                        })
                        .collect(),
                    rest: buf[len..].to_vec(),
                });
            }
            Ok(httparse::Status::Partial) if buf.len() < MAX_HEAD_BYTES => {}
            Ok(httparse::Status::Partial) => {
                return Err(HeadError::Malformed(format!(
                    "request head over {MAX_HEAD_BYTES} bytes"
                )));
            }
            Err(e) => return Err(HeadError::Malformed(e.to_string())),
        }
    }
}

/// Why a request is refused with 403.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refusal {
    Token,
    Origin,
}

/// Checks the token and the Origin. A browser sends `Origin` with every
/// WebSocket handshake: it must be the pad's own page (`http://` + the
/// Host it asked for), so that another page the phone or the desktop
/// shows cannot open the pad even if it learnt the address. Clients that
/// are not browsers send none.
pub fn check(head: &Head, token: &str) -> Result<(), Refusal> {
    if !head.param("t").is_some_and(|t| same_token(t, token)) {
        return Err(Refusal::Token);
    }
    if let Some(origin) = head.header("origin") {
        let host = head.header("host").unwrap_or("");
        let own = format!("http://{host}");
        if host.is_empty() || !origin.eq_ignore_ascii_case(&own) {
            return Err(Refusal::Origin);
        }
    }
    Ok(())
}

/// Writes a complete response and ends it.
pub fn respond(
    stream: &mut TcpStream,
    status: &str,
    content_type: &str,
    body: &[u8],
) -> std::io::Result<()> {
    let head = format!(
        "HTTP/1.1 {status}\r\n\
         Content-Type: {content_type}\r\n\
         Content-Length: {}\r\n\
         Cache-Control: no-store\r\n\
         X-Content-Type-Options: nosniff\r\n\
         Referrer-Policy: no-referrer\r\n\
         Connection: close\r\n\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes())?;
    stream.write_all(body)?;
    stream.flush()
}

/// Answers a WebSocket handshake with 101 (the caller checked the
/// request). `None` if the handshake headers are missing.
pub fn accept_websocket(stream: &mut TcpStream, head: &Head) -> Option<std::io::Result<()>> {
    let key = head.header("sec-websocket-key")?;
    if head.header("sec-websocket-version") != Some("13") {
        return None;
    }
    let accept = tungstenite::handshake::derive_accept_key(key.trim().as_bytes());
    let response = format!(
        "HTTP/1.1 101 Switching Protocols\r\n\
         Upgrade: websocket\r\n\
         Connection: Upgrade\r\n\
         Sec-WebSocket-Accept: {accept}\r\n\r\n"
    );
    Some(
        stream
            .write_all(response.as_bytes())
            .and_then(|()| stream.flush()),
    )
}

/// How long a read may block before the connection loop looks around
/// (pings to send, a phone that took over, the server stopping).
pub const POLL: Duration = Duration::from_millis(20);

#[cfg(test)]
mod tests {
    use super::*;

    fn head(query: &str, headers: &[(&str, &str)]) -> Head {
        Head {
            method: "GET".into(),
            path: "/ws".into(),
            query: query.into(),
            headers: headers
                .iter()
                .map(|(a, b)| ((*a).to_string(), (*b).to_string()))
                .collect(),
            rest: Vec::new(),
        }
    }

    #[test]
    fn token_and_origin() {
        let host = [("Host", "127.0.0.1:8642")];
        assert_eq!(check(&head("t=abc", &host), "abc"), Ok(()));
        assert_eq!(check(&head("x=1&t=abc", &host), "abc"), Ok(()));
        assert_eq!(check(&head("", &host), "abc"), Err(Refusal::Token));
        assert_eq!(check(&head("t=abd", &host), "abc"), Err(Refusal::Token));
        let own = [
            ("Host", "127.0.0.1:8642"),
            ("Origin", "http://127.0.0.1:8642"),
        ];
        assert_eq!(check(&head("t=abc", &own), "abc"), Ok(()));
        let foreign = [
            ("Host", "127.0.0.1:8642"),
            ("Origin", "http://evil.example"),
        ];
        assert_eq!(check(&head("t=abc", &foreign), "abc"), Err(Refusal::Origin));
        let null = [("Host", "127.0.0.1:8642"), ("Origin", "null")];
        assert_eq!(check(&head("t=abc", &null), "abc"), Err(Refusal::Origin));
    }

    #[test]
    fn upgrade_headers() {
        let h = head(
            "",
            &[
                ("Upgrade", "websocket"),
                ("Connection", "keep-alive, Upgrade"),
            ],
        );
        assert!(h.is_websocket_upgrade());
        assert!(!head("", &[("Upgrade", "websocket")]).is_websocket_upgrade());
    }
}

//! The HTTP side: one request per connection, parsed from the bytes the
//! accept loop gathered ([`crate::gate`]), refused unless it carries the
//! token, names one of the server's own addresses as its Host and comes
//! from no foreign page, answered with the embedded page or upgraded to
//! the WebSocket.
//!
//! A hand-rolled responder on `httparse` rather than an HTTP server crate:
//! the WebSocket needs the raw `TcpStream` (read timeouts to notice a
//! silent phone, a clone to close it from the server), which a boxed
//! upgraded stream does not give; and one page plus one upgrade is all
//! there is to serve.

use std::io::Write;
use std::net::{IpAddr, TcpStream};
use std::time::Duration;

use crate::token::same_token;

/// Longest request head accepted (a phone's headers are well under 2 KiB).
pub const MAX_HEAD_BYTES: usize = 16 * 1024;
/// A client has this long, from the moment it is accepted, to send its
/// whole request head (one deadline, not one per read: a byte every few
/// seconds does not keep a connection).
pub const HEAD_DEADLINE: Duration = Duration::from_secs(5);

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
        param(&self.query, name)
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

fn param<'a>(query: &'a str, name: &str) -> Option<&'a str> {
    query
        .split('&')
        .filter_map(|kv| kv.split_once('='))
        .find(|(k, _)| *k == name)
        .map(|(_, v)| v)
}

/// What the first line of a request says about its token, as soon as that
/// line is in: a connection that shows the valid token is let past the
/// caps on strangers; one that shows another is refused without waiting
/// for its headers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FirstLine {
    /// The line is not complete yet.
    Incomplete,
    /// The request names the valid token.
    Token,
    /// No token, or another one.
    NoToken,
    /// Not an HTTP request line (or one longer than a head may be).
    Malformed,
}

/// Reads the request line of `buf` (the bytes received so far).
pub fn first_line(buf: &[u8], token: &str) -> FirstLine {
    let Some(end) = buf.windows(2).position(|w| w == b"\r\n") else {
        return if buf.len() >= MAX_HEAD_BYTES {
            FirstLine::Malformed
        } else {
            FirstLine::Incomplete
        };
    };
    let Ok(line) = std::str::from_utf8(&buf[..end]) else {
        return FirstLine::Malformed;
    };
    let mut parts = line.split(' ');
    let (Some(_method), Some(target), Some(version), None) =
        (parts.next(), parts.next(), parts.next(), parts.next())
    else {
        return FirstLine::Malformed;
    };
    if !version.starts_with("HTTP/") {
        return FirstLine::Malformed;
    }
    let query = target.split_once('?').map_or("", |(_, q)| q);
    if param(query, "t").is_some_and(|t| same_token(t, token)) {
        FirstLine::Token
    } else {
        FirstLine::NoToken
    }
}

/// Parses a complete request head from `buf`: `Ok(None)` while it is
/// incomplete.
pub fn parse_head(buf: &[u8]) -> Result<Option<Head>, String> {
    let mut headers = [httparse::EMPTY_HEADER; 64];
    let mut req = httparse::Request::new(&mut headers);
    match req.parse(buf) {
        Ok(httparse::Status::Complete(len)) => {
            let target = req.path.unwrap_or("/");
            let (path, query) = target.split_once('?').unwrap_or((target, ""));
            Ok(Some(Head {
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
            }))
        }
        Ok(httparse::Status::Partial) if buf.len() < MAX_HEAD_BYTES => Ok(None),
        Ok(httparse::Status::Partial) => Err(format!("request head over {MAX_HEAD_BYTES} bytes")),
        Err(e) => Err(e.to_string()),
    }
}

/// The `Host` values a request may name: the server's own addresses
/// (the loopback names, and the local-network address it serves on), with
/// its port. A page of another name that resolves to this machine (DNS
/// rebinding) names its own host and is refused.
#[derive(Clone, Debug)]
pub struct Hosts {
    names: Vec<String>,
}

impl Hosts {
    pub fn new(port: u16, lan: Option<IpAddr>) -> Self {
        let mut bare = vec![
            "127.0.0.1".to_string(),
            "localhost".to_string(),
            "[::1]".to_string(),
        ];
        if let Some(ip) = lan {
            bare.push(match ip {
                IpAddr::V4(v4) => v4.to_string(),
                IpAddr::V6(v6) => format!("[{v6}]"),
            });
        }
        let mut names: Vec<String> = bare.iter().map(|h| format!("{h}:{port}")).collect();
        // A browser leaves the port out where it is the default one.
        if port == 80 {
            names.extend(bare);
        }
        Self { names }
    }

    pub fn allows(&self, host: &str) -> bool {
        let host = host.trim();
        self.names.iter().any(|n| n.eq_ignore_ascii_case(host))
    }
}

/// Why a request is refused with 403.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refusal {
    Token,
    /// The Host is none of the server's own addresses.
    Host,
    Origin,
}

/// Checks the token, the Host and the Origin. The Host must be one of the
/// server's own addresses ([`Hosts`]). A browser sends `Origin` with every
/// WebSocket handshake: it must be the pad's own page (`http://` + that
/// Host), so that another page the phone or the desktop shows cannot open
/// the pad even if it learnt the address. Clients that are not browsers
/// send none.
pub fn check(head: &Head, token: &str, hosts: &Hosts) -> Result<(), Refusal> {
    if !head.param("t").is_some_and(|t| same_token(t, token)) {
        return Err(Refusal::Token);
    }
    let host = head.header("host").unwrap_or("");
    if !hosts.allows(host) {
        return Err(Refusal::Host);
    }
    if let Some(origin) = head.header("origin") {
        let own = format!("http://{}", host.trim());
        if !origin.trim().eq_ignore_ascii_case(&own) {
            return Err(Refusal::Origin);
        }
    }
    Ok(())
}

/// A complete response: head and body.
pub fn response_bytes(status: &str, content_type: &str, body: &[u8]) -> Vec<u8> {
    let mut bytes = format!(
        "HTTP/1.1 {status}\r\n\
         Content-Type: {content_type}\r\n\
         Content-Length: {}\r\n\
         Cache-Control: no-store\r\n\
         X-Content-Type-Options: nosniff\r\n\
         Referrer-Policy: no-referrer\r\n\
         Connection: close\r\n\r\n",
        body.len()
    )
    .into_bytes();
    bytes.extend_from_slice(body);
    bytes
}

/// Writes a complete response and ends it.
pub fn respond(
    stream: &mut TcpStream,
    status: &str,
    content_type: &str,
    body: &[u8],
) -> std::io::Result<()> {
    stream.write_all(&response_bytes(status, content_type, body))?;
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
    fn token_host_and_origin() {
        let hosts = Hosts::new(8642, None);
        let check = |h: &Head, t: &str| check(h, t, &hosts);
        let host = [("Host", "127.0.0.1:8642")];
        assert_eq!(check(&head("t=abc", &host), "abc"), Ok(()));
        assert_eq!(check(&head("x=1&t=abc", &host), "abc"), Ok(()));
        assert_eq!(check(&head("", &host), "abc"), Err(Refusal::Token));
        assert_eq!(check(&head("t=abd", &host), "abc"), Err(Refusal::Token));
        for ok in ["localhost:8642", "LOCALHOST:8642", "[::1]:8642"] {
            assert_eq!(
                check(&head("t=abc", &[("Host", ok)]), "abc"),
                Ok(()),
                "{ok}"
            );
        }
        // A rebinding page's own name, another port, another address, none.
        for bad in [
            "evil.example:8642",
            "127.0.0.1:9999",
            "192.0.2.7:8642",
            "127.0.0.1",
        ] {
            assert_eq!(
                check(&head("t=abc", &[("Host", bad)]), "abc"),
                Err(Refusal::Host),
                "{bad}"
            );
        }
        assert_eq!(check(&head("t=abc", &[]), "abc"), Err(Refusal::Host));
        let rebinding = [
            ("Host", "evil.example:8642"),
            ("Origin", "http://evil.example:8642"),
        ];
        assert_eq!(check(&head("t=abc", &rebinding), "abc"), Err(Refusal::Host));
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

        let lan = Hosts::new(8642, Some("192.0.2.7".parse().expect("ip")));
        let own = [
            ("Host", "192.0.2.7:8642"),
            ("Origin", "http://192.0.2.7:8642"),
        ];
        assert_eq!(super::check(&head("t=abc", &own), "abc", &lan), Ok(()));
        let port80 = Hosts::new(80, None);
        assert!(port80.allows("127.0.0.1") && port80.allows("localhost:80"));
    }

    #[test]
    fn the_first_line_tells_the_token_before_the_headers() {
        assert_eq!(first_line(b"GET /ws?t=ab", "abc"), FirstLine::Incomplete);
        assert_eq!(
            first_line(b"GET /ws?t=abc HTTP/1.1\r\nHo", "abc"),
            FirstLine::Token
        );
        assert_eq!(
            first_line(b"GET /?x=1&t=abc HTTP/1.1\r\n", "abc"),
            FirstLine::Token
        );
        assert_eq!(
            first_line(b"GET /ws?t=abd HTTP/1.1\r\n", "abc"),
            FirstLine::NoToken
        );
        assert_eq!(first_line(b"GET / HTTP/1.1\r\n", "abc"), FirstLine::NoToken);
        assert_eq!(first_line(b"hello\r\n", "abc"), FirstLine::Malformed);
        assert_eq!(
            first_line(&[b'G'; MAX_HEAD_BYTES], "abc"),
            FirstLine::Malformed
        );
        assert!(
            parse_head(b"GET / HTTP/1.1\r\nHost: x\r\n")
                .expect("ok")
                .is_none()
        );
        let h = parse_head(b"GET /ws?t=1 HTTP/1.1\r\nHost: x\r\n\r\nrest")
            .expect("ok")
            .expect("complete");
        assert_eq!(
            (h.path.as_str(), h.query.as_str(), h.rest.as_slice()),
            ("/ws", "t=1", &b"rest"[..])
        );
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

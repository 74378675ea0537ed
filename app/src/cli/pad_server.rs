//! `fingerwalk pad-server -o TAKE.fwalk.json [--port P] [--lan] [--seconds S]`:
//! records a take from a phone without the editor. The page's full
//! address (token included) is the first line on stdout, so a script can
//! read it; the QR code and messages go to stderr. The take is written
//! (atomically) on Ctrl+C or after S seconds.

use std::io::Write as _;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::RecvTimeoutError;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use fingerwalk_core::session::Foot;
use fingerwalk_pad_server::take::Take;
use fingerwalk_pad_server::{DEFAULT_PORT, PadServer, ServerConfig};

/// Longest `--seconds`: a day.
const MAX_SECONDS: f64 = 86_400.0;
/// How often the loop looks at Ctrl+C and the clock.
const TICK: Duration = Duration::from_millis(50);

pub struct Args<'a> {
    pub output: &'a Path,
    pub port: Option<u16>,
    pub lan: bool,
    pub seconds: Option<f64>,
    pub stats: bool,
}

pub fn run(a: Args<'_>) -> anyhow::Result<()> {
    super::export::check_session_output(a.output)?;
    if let Some(s) = a.seconds
        && !(s.is_finite() && s > 0.0 && s <= MAX_SECONDS)
    {
        anyhow::bail!("--seconds must be above 0 and at most {MAX_SECONDS}, got {s}");
    }
    let port = a.port.unwrap_or(DEFAULT_PORT);
    let (server, events) = PadServer::start(ServerConfig {
        port,
        lan: a.lan,
        notify: None,
    })
    .with_context(|| {
        format!("cannot start the pad server on port {port} (another port: --port P, any free one: --port 0)")
    })?;
    // The first line on stdout: the address, for a script to read.
    let mut out = std::io::stdout().lock();
    writeln!(out, "{}", server.url()).context("stdout")?;
    out.flush().context("stdout")?;
    drop(out);
    if let Ok(qr) = server.qr() {
        eprint!("{}", qr.to_text());
    }
    eprintln!(
        "fingerwalk pad-server: open the address above on the phone (or scan the code){}; {}",
        if a.lan {
            ""
        } else {
            " (loopback only: --lan lets a phone on the local network in)"
        },
        match a.seconds {
            Some(s) => format!("the take is written after {s} s or on Ctrl+C"),
            None => "Ctrl+C ends the take and writes it".to_string(),
        }
    );

    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = Arc::clone(&stop);
        ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst))
            .context("cannot catch Ctrl+C")?;
    }
    let deadline = a
        .seconds
        .map(|s| Instant::now() + Duration::from_secs_f64(s));
    let name = a
        .output
        .file_name()
        .and_then(|n| n.to_str())
        .map(|n| n.trim_end_matches(".json").trim_end_matches(".fwalk"))
        .unwrap_or("phone take");
    let mut take = Take::new(name);
    loop {
        if stop.load(Ordering::SeqCst) || deadline.is_some_and(|d| Instant::now() >= d) {
            break;
        }
        match events.recv_timeout(TICK) {
            Ok(e) => take.push(&e),
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => break,
        }
    }
    while let Ok(e) = events.try_recv() {
        take.push(&e);
    }
    let stats = server.stats();
    drop(server);
    let count = take.events();
    let session = take
        .finish()
        .ok_or_else(|| {
            anyhow::anyhow!(
                "{}: not written, no touch reached the pad",
                a.output.display()
            )
        })?
        .with_context(|| format!("{}: the take is not a valid session", a.output.display()))?;
    session
        .save(a.output)
        .with_context(|| format!("{}: cannot write the take", a.output.display()))?;
    let contacts = session.contacts(Foot::Left).len() + session.contacts(Foot::Right).len();
    eprintln!(
        "fingerwalk pad-server: wrote {} ({:.1} s, {contacts} contacts, {count} pad events)",
        a.output.display(),
        session.duration_secs()
    );
    if a.stats {
        let ms = |v: Option<f32>| v.map_or("-".to_string(), |v| format!("{v:.2}"));
        println!(
            "pad-server stats: events {} connections {} latency_p50_ms {} latency_p95_ms {} rtt_ms {} ignored {}",
            stats.events,
            stats.connections,
            ms(stats.latency_p50_ms),
            ms(stats.latency_p95_ms),
            ms(stats.rtt_ms),
            stats.ignored
        );
    }
    Ok(())
}

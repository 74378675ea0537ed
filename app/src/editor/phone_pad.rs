//! "Phone pad...": a phone or tablet as the finger-walking pad (issue 16).
//! Starts the [`PadServer`] on its own threads, shows its address and QR
//! code, and hands the phone's [`PadEvent`]s, moved onto the UI clock, to
//! the same path as local touch (recording, live preview, trails). The UI
//! thread only drains a channel, so a slow or lost phone never blocks it.
//!
//! The code it shows is one a phone can use: on loopback (the default) no
//! other device can reach the server, so the window says so and shows no
//! code, until the user allows the local network; then the code holds the
//! local-network address. The server runs while the window is open:
//! closing it stops the server (the page is told the session ended).

use std::sync::Arc;
use std::sync::mpsc::Receiver;

use egui::{Color32, Rect, Sense, Vec2 as EVec2};
use fingerwalk_core::session::recorder::PadEvent;
use fingerwalk_pad_server::{DEFAULT_PORT, PadServer, QrMatrix, ServerConfig, TakeStatus};

use super::recording::ActiveRecording;

/// Screen points per QR module (a phone camera reads it from a metre).
const QR_MODULE_PT: f32 = 5.0;
/// Light modules around the code, as the QR standard asks.
const QR_QUIET_MODULES: usize = 4;

struct Running {
    server: PadServer,
    events: Receiver<PadEvent>,
    qr: Option<QrMatrix>,
    lan: bool,
}

/// The phone pad's window and server.
#[derive(Default)]
pub struct PhonePad {
    /// The window is shown.
    pub open: bool,
    /// Listen on the local network (the next start).
    lan: bool,
    running: Option<Running>,
    error: Option<String>,
}

impl PhonePad {
    /// Opens the window and starts the server (if it is not running).
    pub fn open(&mut self, ctx: &egui::Context) {
        self.open = true;
        if self.running.is_none() {
            self.start(ctx);
        }
    }

    pub fn is_running(&self) -> bool {
        self.running.is_some()
    }

    fn start(&mut self, ctx: &egui::Context) {
        let repaint = ctx.clone();
        let config = |port| ServerConfig {
            port,
            lan: self.lan,
            notify: Some(Arc::new({
                let repaint = repaint.clone();
                move || repaint.request_repaint()
            })),
        };
        // The usual port first (a bookmarked address keeps working), any
        // free one if it is taken.
        let started =
            PadServer::start(config(DEFAULT_PORT)).or_else(|_| PadServer::start(config(0)));
        match started {
            Ok((server, events)) => {
                let qr = server.qr().ok();
                self.running = Some(Running {
                    qr,
                    events,
                    lan: self.lan,
                    server,
                });
                self.error = None;
            }
            Err(e) => self.error = Some(format!("cannot start the phone pad: {e}")),
        }
    }

    /// Stops the server: the phone's feet are lifted and its page told
    /// the session ended.
    pub fn stop(&mut self) {
        if let Some(r) = self.running.take() {
            r.server.close("the editor stopped the phone pad");
        }
    }

    /// The running server (its address, figures).
    pub fn server(&self) -> Option<&PadServer> {
        self.running.as_ref().map(|r| &r.server)
    }

    /// The phone's events since the last frame, on the UI clock (never
    /// later than `now`): each keeps its age, measured on the server's
    /// clock, so the two clocks need not run at the same rate (a test
    /// harness steps the UI clock by a fixed amount per frame).
    pub fn poll(&mut self, now: f64) -> Vec<PadEvent> {
        let Some(r) = &self.running else {
            return Vec::new();
        };
        let ui_minus_server = now - r.server.now_secs();
        r.events
            .try_iter()
            .map(|mut e| {
                e.time_secs = (e.time_secs + ui_minus_server).min(now);
                e
            })
            .collect()
    }

    /// One line for the status bar while the server runs: connection,
    /// event rate, latency.
    pub fn status(&self) -> Option<String> {
        self.running.as_ref().map(|r| r.server.stats().summary())
    }

    /// The window: address, QR code, the local-network switch, figures.
    /// Tells the phone's page about the take (`recording`, at `now` on the
    /// UI clock); true when the phone asked to stop it (its Stop button).
    pub(super) fn window(
        &mut self,
        ctx: &egui::Context,
        recording: Option<&ActiveRecording>,
        now: f64,
    ) -> bool {
        let stop_asked = self.running.as_ref().is_some_and(|r| {
            r.server.set_take(match recording {
                None => TakeStatus::Idle,
                Some(rec) if rec.recorder.is_none() => TakeStatus::Armed,
                Some(rec) => TakeStatus::Recording {
                    secs: f64::from(rec.take_time(now)),
                },
            });
            r.server.take_stop_request()
        }) && recording.is_some();
        if !self.open {
            return stop_asked;
        }
        let mut open = true;
        let mut restart = false;
        let mut stop = false;
        egui::Window::new("Phone pad")
            .open(&mut open)
            .resizable(false)
            .collapsible(false)
            .show(ctx, |ui| {
                if let Some(e) = &self.error {
                    ui.colored_label(Color32::from_rgb(230, 80, 80), e);
                }
                match &self.running {
                    Some(r) if r.lan => {
                        ui.label("Scan the code with the phone or tablet, on the same Wi-Fi, or open this address:");
                        ui.horizontal(|ui| {
                            ui.monospace(r.server.url());
                            if ui.small_button("Copy").clicked() {
                                ui.ctx().copy_text(r.server.url().to_string());
                            }
                        });
                        if let Some(qr) = &r.qr {
                            qr_ui(ui, qr);
                        }
                        ui.colored_label(
                            Color32::from_rgb(230, 170, 60),
                            "Every device on this network can reach the page (plain HTTP): only the token in the address keeps it from walking the pad.",
                        );
                        ui.label(r.server.stats().summary());
                    }
                    Some(r) => {
                        ui.colored_label(
                            Color32::from_rgb(230, 170, 60),
                            "No phone can open the pad yet: it listens on 127.0.0.1, this computer's own loopback address, which no other device can reach.",
                        );
                        ui.label("To use a phone or tablet on the same Wi-Fi, allow the local network below; the code then appears here.");
                        ui.horizontal(|ui| {
                            ui.label("A browser on this computer:");
                            ui.monospace(r.server.url());
                            if ui.small_button("Copy").clicked() {
                                ui.ctx().copy_text(r.server.url().to_string());
                            }
                        });
                        ui.label(r.server.stats().summary());
                    }
                    None => {
                        ui.label("The phone pad is stopped.");
                    }
                }
                ui.separator();
                let was = self.lan;
                ui.checkbox(&mut self.lan, "Allow the local network (phones on the same Wi-Fi may connect, with the address's token)");
                restart = was != self.lan;
                ui.horizontal(|ui| {
                    if self.running.is_some() {
                        stop = ui.button("Stop").clicked();
                    } else {
                        restart |= ui.button("Start").clicked();
                    }
                });
                ui.weak("The address's token is the key: anyone who can read it may walk the pad. Closing this window stops the phone pad.");
            });
        if stop || !open {
            self.stop();
        }
        if restart && open {
            self.stop();
            self.start(ctx);
        }
        self.open = open;
        stop_asked
    }
}

/// Paints the QR code as rectangles on a light square.
fn qr_ui(ui: &mut egui::Ui, qr: &QrMatrix) {
    let n = qr.width() + 2 * QR_QUIET_MODULES;
    let side = n as f32 * QR_MODULE_PT;
    let (rect, _) = ui.allocate_exact_size(EVec2::splat(side), Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 0.0, Color32::WHITE);
    let q = QR_QUIET_MODULES as f32 * QR_MODULE_PT;
    for y in 0..qr.width() {
        for x in 0..qr.width() {
            if qr.dark(x, y) {
                let min =
                    rect.min + EVec2::new(q + x as f32 * QR_MODULE_PT, q + y as f32 * QR_MODULE_PT);
                painter.rect_filled(
                    Rect::from_min_size(min, EVec2::splat(QR_MODULE_PT)),
                    0.0,
                    Color32::BLACK,
                );
            }
        }
    }
}

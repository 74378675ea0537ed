//! "Phone pad...": a phone or tablet as the finger-walking pad (issue 16).
//! Starts the [`PadServer`] on its own threads, shows its address and QR
//! code, and hands the phone's [`PadEvent`]s, moved onto the UI clock, to
//! the same path as local touch (recording, live preview, trails). The UI
//! thread only drains a channel, so a slow or lost phone never blocks it.

use std::sync::Arc;
use std::sync::mpsc::Receiver;

use egui::{Color32, Rect, Sense, Vec2 as EVec2};
use fingerwalk_core::session::recorder::PadEvent;
use fingerwalk_pad_server::{DEFAULT_PORT, PadServer, QrMatrix, ServerConfig};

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

    /// Stops the server: the phone's feet are lifted.
    pub fn stop(&mut self) {
        self.running = None;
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
    pub fn window(&mut self, ctx: &egui::Context) {
        if !self.open {
            return;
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
                    Some(r) => {
                        ui.label("Open this address on the phone or tablet, or scan the code:");
                        ui.horizontal(|ui| {
                            ui.monospace(r.server.url());
                            if ui.small_button("Copy").clicked() {
                                ui.ctx().copy_text(r.server.url().to_string());
                            }
                        });
                        if let Some(qr) = &r.qr {
                            qr_ui(ui, qr);
                        }
                        ui.label(r.server.stats().summary());
                        if !r.lan {
                            ui.weak("This machine only: turn on the local network for a phone on the same Wi-Fi.");
                        }
                    }
                    None => {
                        ui.label("The phone pad is stopped.");
                    }
                }
                ui.separator();
                let was = self.lan;
                ui.checkbox(&mut self.lan, "Local network (phones on the same Wi-Fi may connect, with the address's token)");
                restart = was != self.lan;
                ui.horizontal(|ui| {
                    if self.running.is_some() {
                        stop = ui.button("Stop").clicked();
                    } else {
                        restart |= ui.button("Start").clicked();
                    }
                });
                ui.weak("The address's token is the key: anyone who can read it may walk the pad.");
            });
        // Closing the window keeps the phone pad running (the status bar
        // shows it; File > Phone pad... brings the window back): only Stop
        // stops it.
        if stop {
            self.stop();
        }
        if restart {
            self.stop();
            self.start(ctx);
        }
        self.open = open;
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

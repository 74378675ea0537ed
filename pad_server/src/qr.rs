//! The page's address as a QR code: a matrix of modules that the editor
//! paints and the command line prints, so that a phone's camera opens it.

use qrcode::{Color, EcLevel, QrCode};

use crate::Error;

/// A QR code's modules, row by row (`true` is dark).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct QrMatrix {
    width: usize,
    modules: Vec<bool>,
}

impl QrMatrix {
    /// Encodes `text` with medium error correction (a screen photographed
    /// at an angle still reads).
    pub fn encode(text: &str) -> Result<Self, Error> {
        let code = QrCode::with_error_correction_level(text, EcLevel::M)
            .map_err(|e| Error::Qr(e.to_string()))?;
        Ok(Self {
            width: code.width(),
            modules: code
                .to_colors()
                .into_iter()
                .map(|c| c == Color::Dark)
                .collect(),
        })
    }

    /// Modules along a side (without the quiet zone).
    pub fn width(&self) -> usize {
        self.width
    }

    /// Whether the module at column `x`, row `y` is dark (outside: light).
    pub fn dark(&self, x: usize, y: usize) -> bool {
        x < self.width && y < self.width && self.modules[y * self.width + x]
    }

    /// The code as text for a terminal: two rows per line with half-block
    /// characters, dark on light, with a two-module quiet zone.
    pub fn to_text(&self) -> String {
        let q = 2usize;
        let n = self.width + 2 * q;
        let at = |x: usize, y: usize| x >= q && y >= q && self.dark(x - q, y - q);
        let mut s = String::new();
        for row in (0..n).step_by(2) {
            for x in 0..n {
                // Light modules are drawn (terminals are mostly dark).
                let top = !at(x, row);
                let bottom = row + 1 < n && !at(x, row + 1);
                s.push(match (top, bottom) {
                    (true, true) => '\u{2588}',
                    (true, false) => '\u{2580}',
                    (false, true) => '\u{2584}',
                    (false, false) => ' ',
                });
            }
            s.push('\n');
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_address_encodes_to_a_square_with_finder_patterns() {
        let q = QrMatrix::encode("http://192.168.1.20:8642/?t=0123456789abcdef0123456789abcdef")
            .expect("encode");
        assert!(q.width() >= 21 && (q.width() - 21).is_multiple_of(4));
        // The finder pattern's corner and its light ring.
        assert!(q.dark(0, 0) && q.dark(6, 0) && q.dark(0, 6));
        assert!(!q.dark(1, 1) && q.dark(2, 2));
        assert!(!q.dark(q.width(), 0));
        assert_eq!(q.to_text().lines().count(), (q.width() + 4).div_ceil(2));
    }
}

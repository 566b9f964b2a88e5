//! Colours: an 8-bit RGBA colour, as the canvas draws it and the display list and the
//! figures' descriptions record it (`#rrggbb`), and the kit's three neutral ones.

/// An 8-bit colour with alpha.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Color(pub u8, pub u8, pub u8, pub u8);

impl Color {
    /// Opaque colour.
    pub const fn rgb(r: u8, g: u8, b: u8) -> Self {
        Color(r, g, b, 255)
    }

    /// The same colour with alpha `a`.
    pub const fn alpha(self, a: u8) -> Self {
        Color(self.0, self.1, self.2, a)
    }

    /// `#rrggbb` (and `aa` when not opaque).
    pub fn hex(self) -> String {
        if self.3 == 255 {
            format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
        } else {
            format!("#{:02x}{:02x}{:02x}{:02x}", self.0, self.1, self.2, self.3)
        }
    }
}

/// White.
pub const WHITE: Color = Color::rgb(255, 255, 255);
/// Near-black background of the plots.
pub const BLACK: Color = Color::rgb(12, 12, 16);
/// Grey for "no data".
pub const GREY: Color = Color::rgb(70, 70, 76);

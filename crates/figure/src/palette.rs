//! The figures' colours: viridis and cividis for quantities (perceptually uniform and
//! readable with the common colour-vision deficiencies), Okabe–Ito for categories.

use super::canvas::Color;

/// Interpolates linearly between evenly spaced colour stops; t in [0, 1] (NaN reads as 0).
fn ramp(stops: &[(u8, u8, u8)], t: f32) -> Color {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let f = t * (stops.len() - 1) as f32;
    let i = (f as usize).min(stops.len() - 2);
    let u = f - i as f32;
    let (a, b) = (stops[i], stops[i + 1]);
    let l = |x: u8, y: u8| (x as f32 + (y as f32 - x as f32) * u).round() as u8;
    Color::rgb(l(a.0, b.0), l(a.1, b.1), l(a.2, b.2))
}

/// The viridis colour map (van der Walt and Smith, 2015), from 9 of its published colours.
pub fn viridis(t: f32) -> Color {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    ramp(&STOPS, t)
}

/// The cividis colour map (Nuñez, Anderton and Renslow, 2018), from 5 of its published
/// colours: blue to yellow, the same for viewers with and without red-green deficiency.
pub fn cividis(t: f32) -> Color {
    const STOPS: [(u8, u8, u8); 5] = [
        (0, 32, 77),
        (65, 77, 107),
        (124, 123, 120),
        (188, 175, 111),
        (255, 234, 70),
    ];
    ramp(&STOPS, t)
}

/// Moreland's diverging "cool to warm" map (Moreland 2009, "Diverging Color Maps for
/// Scientific Visualization"), from 5 of its published colours: blue through grey to red,
/// for signed quantities centred on 0 (blue and red stay apart for red-green
/// deficiencies).
pub fn coolwarm(t: f32) -> Color {
    const STOPS: [(u8, u8, u8); 5] = [
        (59, 76, 192),
        (141, 176, 254),
        (221, 221, 221),
        (244, 154, 123),
        (180, 4, 38),
    ];
    ramp(&STOPS, t)
}

/// A colour map by name, as the figure descriptions name it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Palette {
    /// [`viridis`].
    Viridis,
    /// [`cividis`].
    Cividis,
    /// [`coolwarm`], diverging: for signed quantities with 0 in the middle.
    Coolwarm,
}

impl Palette {
    /// The colour at t ∈ [0, 1].
    pub fn at(self, t: f32) -> Color {
        match self {
            Palette::Viridis => viridis(t),
            Palette::Cividis => cividis(t),
            Palette::Coolwarm => coolwarm(t),
        }
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Palette::Viridis => "viridis",
            Palette::Cividis => "cividis",
            Palette::Coolwarm => "coolwarm",
        }
    }
}

/// The Okabe–Ito palette (Okabe and Ito, "Color Universal Design", 2008): eight colours that
/// stay distinct under protanopia, deuteranopia and tritanopia.
pub mod okabe_ito {
    use super::Color;
    /// Black.
    pub const BLACK: Color = Color::rgb(0, 0, 0);
    /// Orange.
    pub const ORANGE: Color = Color::rgb(230, 159, 0);
    /// Sky blue.
    pub const SKY_BLUE: Color = Color::rgb(86, 180, 233);
    /// Bluish green.
    pub const BLUISH_GREEN: Color = Color::rgb(0, 158, 115);
    /// Yellow.
    pub const YELLOW: Color = Color::rgb(240, 228, 66);
    /// Blue.
    pub const BLUE: Color = Color::rgb(0, 114, 178);
    /// Vermillion.
    pub const VERMILLION: Color = Color::rgb(213, 94, 0);
    /// Reddish purple.
    pub const REDDISH_PURPLE: Color = Color::rgb(204, 121, 167);
}

/// Most kd-tree levels a picture draws (`dump --depth` goes up to 16); each has its own
/// colour in [`depth_colour`].
pub const DEPTH_COLOURS: usize = 16;

/// A distinct colour for each kd-tree depth, 0 to 15 (black left out: the plots are dark).
/// The first seven are Okabe–Ito's, which the default pictures (six levels) use; the
/// deeper levels take nine further colours chosen to stay apart from those on a dark
/// plot, so that no two levels a picture draws share a colour (before, level 7 came back
/// to the root's orange). Depths past 15 are not drawn; they take the last colour.
pub fn depth_colour(depth: u32) -> Color {
    use okabe_ito::*;
    const ORDER: [Color; DEPTH_COLOURS] = [
        ORANGE,
        SKY_BLUE,
        BLUISH_GREEN,
        YELLOW,
        VERMILLION,
        REDDISH_PURPLE,
        BLUE,
        Color::rgb(250, 250, 250), // white
        Color::rgb(153, 153, 51),  // olive
        Color::rgb(255, 170, 187), // pink
        Color::rgb(170, 238, 255), // pale cyan
        Color::rgb(140, 90, 50),   // brown
        Color::rgb(187, 255, 153), // pale green
        Color::rgb(170, 130, 255), // lilac
        Color::rgb(200, 200, 120), // sand
        Color::rgb(110, 110, 200), // slate blue
    ];
    ORDER[(depth as usize).min(DEPTH_COLOURS - 1)]
}

/// Neutral grey for the photons of a kd-tree view, so that the planes' colours read.
pub const NEUTRAL: Color = Color::rgb(150, 150, 150);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_hit_their_end_colours() {
        assert_eq!(viridis(0.0), Color::rgb(68, 1, 84));
        assert_eq!(viridis(1.0), Color::rgb(253, 231, 37));
        assert_eq!(cividis(0.0), Color::rgb(0, 32, 77));
        assert_eq!(cividis(f32::NAN), cividis(0.0));
        assert_eq!(depth_colour(0), okabe_ito::ORANGE);
    }

    /// Every level a kd-tree picture can draw has a colour of its own, apart from the
    /// others and from the plots' black.
    #[test]
    fn depth_colours_never_repeat() {
        let rgb = |c: Color| [c.0 as f32, c.1 as f32, c.2 as f32];
        for i in 0..DEPTH_COLOURS as u32 {
            let a = rgb(depth_colour(i));
            assert!(
                a.iter().sum::<f32>() > 200.0,
                "level {i} is too dark for a black plot"
            );
            for j in 0..i {
                let b = rgb(depth_colour(j));
                let d = a
                    .iter()
                    .zip(b)
                    .map(|(x, y)| (x - y).powi(2))
                    .sum::<f32>()
                    .sqrt();
                assert!(d > 60.0, "levels {j} and {i} are {d:.0} apart in RGB");
            }
        }
    }
}

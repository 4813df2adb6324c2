//! The typefaces shirt numbers are drawn and read in, split by what each may be used for.
//!
//! Real shirts use club typefaces, so a reader built from one font and measured on the same
//! font says little. Every embedded number font belongs to exactly one group:
//! - [`FontPurpose::Template`]: the jersey reader builds its digit templates from these, and the
//!   synthetic renderer draws in the first of them (DejaVu Sans Bold) unless told otherwise;
//! - [`FontPurpose::Tuning`]: never used for templates; reader parameters may be tuned on
//!   clips drawn in them;
//! - [`FontPurpose::Report`]: neither templates nor tuning: figures on them are what the reader
//!   does on a typeface it has never seen.
//!
//! The DejaVu fonts come from the `dejavu` crate; the others are SIL Open Font Licence fonts
//! embedded from `data/fonts/` (their licences are in `data/fonts/licences/`), so tests and
//! renders need no system fonts. Groups are split by family: no family is in two groups.

use ab_glyph::{Font, FontRef, PxScale};

/// What a number font may be used for (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FontPurpose {
    Template,
    Tuning,
    Report,
}

impl FontPurpose {
    pub fn as_str(self) -> &'static str {
        match self {
            FontPurpose::Template => "template",
            FontPurpose::Tuning => "tuning",
            FontPurpose::Report => "report",
        }
    }
}

/// One embedded number typeface.
#[derive(Debug, Clone, Copy)]
pub struct NumberFont {
    /// Name on the command line (`gsr synth --number-font NAME`).
    pub name: &'static str,
    /// Family (the unit of the template / tuning / report split).
    pub family: &'static str,
    /// What its digits look like.
    pub look: &'static str,
    pub purpose: FontPurpose,
    bytes: fn() -> &'static [u8],
}

impl NumberFont {
    /// The TTF/OTF bytes.
    pub fn bytes(&self) -> &'static [u8] {
        (self.bytes)()
    }

    /// The parsed font; every embedded font parses (a unit test checks it).
    pub fn font(&self) -> Option<FontRef<'static>> {
        FontRef::try_from_slice(self.bytes()).ok()
    }
}

macro_rules! data_font {
    ($file:literal) => {
        || include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/data/fonts/", $file))
    };
}

/// Every embedded number font. The first is the renderer's default.
static NUMBER_FONTS: [NumberFont; 16] = [
    NumberFont {
        name: "dejavu-sans-bold",
        family: "DejaVu",
        look: "humanist sans, bold",
        purpose: FontPurpose::Template,
        bytes: dejavu::sans::bold,
    },
    NumberFont {
        name: "dejavu-sans-condensed-bold",
        family: "DejaVu",
        look: "humanist sans, condensed bold",
        purpose: FontPurpose::Template,
        bytes: dejavu::sans_condensed::bold,
    },
    NumberFont {
        name: "dejavu-sans",
        family: "DejaVu",
        look: "humanist sans, regular",
        purpose: FontPurpose::Template,
        bytes: dejavu::sans::regular,
    },
    NumberFont {
        name: "dejavu-serif-bold",
        family: "DejaVu",
        look: "serif, bold",
        purpose: FontPurpose::Template,
        bytes: dejavu::serif::bold,
    },
    NumberFont {
        name: "dejavu-sans-mono-bold",
        family: "DejaVu",
        look: "monospaced sans, bold",
        purpose: FontPurpose::Template,
        bytes: dejavu::sans_mono::bold,
    },
    NumberFont {
        name: "liberation-sans-bold",
        family: "Liberation",
        look: "neo-grotesque sans, bold",
        purpose: FontPurpose::Template,
        bytes: data_font!("LiberationSans-Bold.ttf"),
    },
    NumberFont {
        name: "bebas-neue-bold",
        family: "Bebas Neue",
        look: "condensed display sans, bold",
        purpose: FontPurpose::Template,
        bytes: data_font!("BebasNeue-Bold.otf"),
    },
    NumberFont {
        name: "comfortaa-bold",
        family: "Comfortaa",
        look: "rounded geometric, medium stroke",
        purpose: FontPurpose::Template,
        bytes: data_font!("Comfortaa-Bold.ttf"),
    },
    NumberFont {
        name: "lato-black",
        family: "Lato",
        look: "humanist sans, black",
        purpose: FontPurpose::Tuning,
        bytes: data_font!("Lato-Black.ttf"),
    },
    NumberFont {
        name: "yanone-kaffeesatz-bold",
        family: "Yanone Kaffeesatz",
        look: "condensed humanist, bold",
        purpose: FontPurpose::Tuning,
        bytes: data_font!("YanoneKaffeesatz-Bold.otf"),
    },
    NumberFont {
        name: "cantarell-extrabold",
        family: "Cantarell",
        look: "humanist sans, extra bold, wide",
        purpose: FontPurpose::Tuning,
        bytes: data_font!("Cantarell-ExtraBold.otf"),
    },
    NumberFont {
        name: "league-spartan-bold",
        family: "League Spartan",
        look: "geometric sans, bold",
        purpose: FontPurpose::Report,
        bytes: data_font!("LeagueSpartan-Bold.otf"),
    },
    NumberFont {
        name: "dosis-extrabold",
        family: "Dosis",
        look: "rounded condensed, extra bold (dotted zero)",
        purpose: FontPurpose::Report,
        bytes: data_font!("Dosis-ExtraBold.otf"),
    },
    NumberFont {
        name: "quicksand-bold",
        family: "Quicksand",
        look: "rounded geometric, light stroke",
        purpose: FontPurpose::Report,
        bytes: data_font!("Quicksand-Bold.ttf"),
    },
    NumberFont {
        name: "jura-bold",
        family: "Jura",
        look: "square technical sans, bold",
        purpose: FontPurpose::Report,
        bytes: data_font!("Jura-Bold.otf"),
    },
    NumberFont {
        name: "inter-extrabold",
        family: "Inter",
        look: "neo-grotesque sans, extra bold",
        purpose: FontPurpose::Report,
        bytes: data_font!("Inter-ExtraBold.otf"),
    },
];

/// Every embedded number font, the renderer's default first.
pub fn number_fonts() -> impl Iterator<Item = &'static NumberFont> {
    NUMBER_FONTS.iter()
}

/// Fonts are equal when their names are (names are unique: a unit test checks it).
impl PartialEq for NumberFont {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

/// The number font called `name`.
pub fn number_font(name: &str) -> Option<&'static NumberFont> {
    number_fonts().find(|f| f.name == name)
}

/// The renderer's default number font (DejaVu Sans Bold).
pub fn default_number_font() -> &'static NumberFont {
    number_fonts().next().expect("the font table is not empty")
}

/// The names of every number font, comma-separated (for messages).
pub fn number_font_names() -> String {
    number_fonts()
        .map(|f| f.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// Height of the digit "8" over the font's pixel scale (ascent - descent), measured on its
/// outline's pixel bounds at 200 px (rounded out to whole pixels, and with the overshoot of a
/// round digit): the factor that turns a wanted digit height into a scale. Falls back to 0.63 (about
/// DejaVu's) when the glyph is missing.
pub fn digit_height_of_scale(font: &FontRef) -> f32 {
    const PROBE_PX: f32 = 200.0;
    let glyph = font.glyph_id('8').with_scale(PxScale::from(PROBE_PX));
    font.outline_glyph(glyph)
        .map(|o| o.px_bounds().height() / PROBE_PX)
        .filter(|r| r.is_finite() && *r > 0.1 && *r < 1.5)
        .unwrap_or(0.63)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_font_parses_and_has_all_ten_digits() {
        for f in number_fonts() {
            let font = f
                .font()
                .unwrap_or_else(|| panic!("{} does not parse", f.name));
            for d in '0'..='9' {
                let g = font.glyph_id(d).with_scale(PxScale::from(40.0));
                assert!(font.outline_glyph(g).is_some(), "{} has no {d}", f.name);
            }
            let r = digit_height_of_scale(&font);
            assert!((0.3..1.0).contains(&r), "{}: digit height {r}", f.name);
        }
    }

    #[test]
    fn names_are_unique_and_no_family_is_in_two_groups() {
        let all: Vec<_> = number_fonts().collect();
        assert_eq!(all.len(), 16);
        for (i, a) in all.iter().enumerate() {
            for b in &all[i + 1..] {
                assert_ne!(a.name, b.name);
                if a.family == b.family {
                    assert_eq!(a.purpose, b.purpose, "{} and {}", a.name, b.name);
                }
            }
        }
        for p in [
            FontPurpose::Template,
            FontPurpose::Tuning,
            FontPurpose::Report,
        ] {
            assert!(all.iter().filter(|f| f.purpose == p).count() >= 3);
        }
        assert_eq!(default_number_font().name, "dejavu-sans-bold");
        assert!(number_font("quicksand-bold").is_some());
        assert!(number_font("comic-sans").is_none());
    }
}

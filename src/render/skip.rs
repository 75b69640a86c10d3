//! Which "skip what the scene doesn't need" decisions a render makes. All are on by default;
//! turning them off (`rayme render --no-skip ...`) does the work anyway, with results that
//! change nothing in the image (except adaptive AA, which then refines every pixel), so the
//! gain of each decision can be measured side by side.

use crate::error::{Error, Result};
use std::fmt;
use std::str::FromStr;

/// Work-skipping switches (true = skip the unneeded work).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SkipWork {
    /// Cull lights by range, spot cone, faintness and facing before any shadow ray.
    pub lights: bool,
    /// No texture lookup for untextured materials.
    pub untextured: bool,
    /// No specular term for a black specular colour.
    pub black_specular: bool,
    /// No reflection/refraction rays (or Fresnel work) for surfaces that neither reflect nor
    /// transmit, and recursion cut by the minimum contribution.
    pub secondary: bool,
    /// Plain any-hit shadow queries for every shadow ray that cannot meet a transparent or
    /// non-shadow-casting surface (the transparent-shadow walk only near those).
    pub shadows: bool,
    /// Adaptive AA refines only pixels whose first samples disagree.
    pub aa: bool,
    /// No camera rays through a tile that sees none of the scene (its pixels take what a miss
    /// sees, when that does not depend on the direction).
    pub empty_tiles: bool,
    /// Where the view's guide learnt that a parallel light (a sun) reaches none of a cell's
    /// learning points or its neighbours', only one hit in eight traces its shadow rays there
    /// (weighed eight times; an unbiased roulette).
    pub unseen_suns: bool,
}

impl SkipWork {
    /// Every skip on (the default).
    pub const ALL: SkipWork = SkipWork {
        lights: true,
        untextured: true,
        black_specular: true,
        secondary: true,
        shadows: true,
        aa: true,
        empty_tiles: true,
        unseen_suns: true,
    };
    /// Every skip off: all work done.
    pub const NONE: SkipWork = SkipWork {
        lights: false,
        untextured: false,
        black_specular: false,
        secondary: false,
        shadows: false,
        aa: false,
        empty_tiles: false,
        unseen_suns: false,
    };

    /// These skips with the ones named in `spec` turned off: a comma-separated list of
    /// `lights`, `untextured`, `black-specular`, `shading` (both of those), `secondary`,
    /// `shadows`, `aa`, `empty-tiles`, `unseen-suns`, or `all`.
    pub fn without(mut self, spec: &str) -> Result<SkipWork> {
        for name in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            match name.to_ascii_lowercase().as_str() {
                "all" => self = SkipWork::NONE,
                "lights" => self.lights = false,
                "untextured" => self.untextured = false,
                "black-specular" => self.black_specular = false,
                "shading" => (self.untextured, self.black_specular) = (false, false),
                "secondary" => self.secondary = false,
                "shadows" => self.shadows = false,
                "aa" => self.aa = false,
                "empty-tiles" => self.empty_tiles = false,
                "unseen-suns" => self.unseen_suns = false,
                other => {
                    return Err(Error::Invalid(format!(
                        "unknown skip {other:?}; expected all, lights, untextured, black-specular, shading, secondary, shadows, aa, empty-tiles or unseen-suns"
                    )))
                }
            }
        }
        Ok(self)
    }
}

impl Default for SkipWork {
    fn default() -> Self {
        SkipWork::ALL
    }
}

/// Parses the list of skips to turn off (see [`SkipWork::without`]).
impl FromStr for SkipWork {
    type Err = Error;
    fn from_str(s: &str) -> Result<SkipWork> {
        SkipWork::ALL.without(s)
    }
}

impl fmt::Display for SkipWork {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let off: Vec<&str> = [
            (self.lights, "lights"),
            (self.untextured, "untextured"),
            (self.black_specular, "black-specular"),
            (self.secondary, "secondary"),
            (self.shadows, "shadows"),
            (self.aa, "aa"),
            (self.empty_tiles, "empty-tiles"),
            (self.unseen_suns, "unseen-suns"),
        ]
        .iter()
        .filter(|(on, _)| !on)
        .map(|(_, name)| *name)
        .collect();
        if off.is_empty() {
            f.write_str("all skips on")
        } else {
            write!(f, "skips off: {}", off.join(","))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_lists_and_rejects_unknown_names() {
        assert_eq!("all".parse::<SkipWork>().unwrap(), SkipWork::NONE);
        let s: SkipWork = "lights, aa".parse().unwrap();
        assert!(!s.lights && !s.aa && s.untextured && s.black_specular && s.secondary && s.shadows);
        let shading: SkipWork = "shading".parse().unwrap();
        assert!(!shading.untextured && !shading.black_specular && shading.lights);
        assert_eq!(shading.to_string(), "skips off: untextured,black-specular");
        assert_eq!(s.to_string(), "skips off: lights,aa");
        assert_eq!(SkipWork::ALL.to_string(), "all skips on");
        assert!("light".parse::<SkipWork>().is_err());
        let suns: SkipWork = "unseen-suns,empty-tiles".parse().unwrap();
        assert!(!suns.unseen_suns && !suns.empty_tiles && suns.lights);
        assert_eq!(suns.to_string(), "skips off: empty-tiles,unseen-suns");
    }
}

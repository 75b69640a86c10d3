//! Viewer scripts: camera moves and key presses, one per line, so the viewer can be driven
//! without a person (tests, CI, benchmarks).
//!
//! ```text
//! # comments and blank lines are ignored
//! orbit 10 -5        # yaw and pitch, degrees
//! pan 0.1 0          # right and up, fractions of the view's height
//! zoom 0.8           # multiply the distance to the target
//! fly 0 0 2.5        # right, up, forward, world units
//! key m              # a key: b m f t [ ] s r h (see `rayme view --help`)
//! click 320 180      # trace that pixel's rays and draw them
//! wait 20            # let 20 frames pass (refinement goes on)
//! ```

use super::{Input, Key};
use crate::error::{Error, Result};
use std::path::Path;

/// One step of a script.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Step {
    /// Apply an input at the start of a frame.
    Input(Input),
    /// Let this many frames pass.
    Wait(u32),
}

/// Parses a script file.
pub fn load(path: &Path) -> Result<Vec<Step>> {
    let text = crate::files::read_text(path, crate::files::FileRole::Script)?;
    parse(&text).map_err(|m| Error::parse(path, m))
}

/// Parses script text; errors name the line.
pub fn parse(text: &str) -> std::result::Result<Vec<Step>, String> {
    let mut steps = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let mut words = line.split_whitespace();
        let command = words.next().unwrap_or("");
        let args: Vec<&str> = words.collect();
        let at = |m: String| format!("line {}: {m}", n + 1);
        let numbers = |count: usize| -> std::result::Result<Vec<f32>, String> {
            if args.len() != count {
                return Err(at(format!("{command} takes {count} numbers, got {}", args.len())));
            }
            args.iter()
                .map(|a| {
                    a.parse::<f32>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| at(format!("{a:?} is not a finite number")))
                })
                .collect()
        };
        let step = match command {
            "orbit" => {
                let v = numbers(2)?;
                Step::Input(Input::Orbit {
                    yaw_deg: v[0],
                    pitch_deg: v[1],
                })
            }
            "pan" => {
                let v = numbers(2)?;
                Step::Input(Input::Pan { right: v[0], up: v[1] })
            }
            "zoom" => {
                let v = numbers(1)?;
                if v[0] <= 0.0 {
                    return Err(at(format!("zoom factor {} must be positive", v[0])));
                }
                Step::Input(Input::Zoom(v[0]))
            }
            "fly" => {
                let v = numbers(3)?;
                Step::Input(Input::Fly {
                    right: v[0],
                    up: v[1],
                    forward: v[2],
                })
            }
            "click" => {
                let v = numbers(2)?;
                if v.iter().any(|&c| c < 0.0 || c.fract() != 0.0) {
                    return Err(at("click takes pixel coordinates (whole numbers, 0 or more)".into()));
                }
                Step::Input(Input::Trace(v[0] as u32, v[1] as u32))
            }
            "focus" => {
                let v = numbers(2)?;
                if v.iter().any(|&c| c < 0.0 || c.fract() != 0.0) {
                    return Err(at("focus takes pixel coordinates (whole numbers, 0 or more)".into()));
                }
                Step::Input(Input::Focus(v[0] as u32, v[1] as u32))
            }
            "key" => match args.as_slice() {
                [name] => Step::Input(Input::Key(
                    Key::from_name(name).ok_or_else(|| at(format!("unknown key {name:?}")))?,
                )),
                _ => return Err(at("key takes one key name".into())),
            },
            "wait" => match args.as_slice() {
                [count] => Step::Wait(
                    count
                        .parse()
                        .ok()
                        .filter(|&c: &u32| c <= 100_000)
                        .ok_or_else(|| at(format!("{count:?} is not a frame count (0-100000)")))?,
                ),
                _ => return Err(at("wait takes one frame count".into())),
            },
            other => {
                return Err(at(format!(
                    "unknown command {other:?}; expected orbit, pan, zoom, fly, click, focus, key or wait"
                )))
            }
        };
        steps.push(step);
    }
    Ok(steps)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scripts_parse_and_errors_name_the_line() {
        let steps = parse("# a tour\norbit 10 -5\n\nzoom 0.5 # closer\nkey m\nwait 3\nfly 0 1 2\npan 0.1 0\n").unwrap();
        assert_eq!(
            steps,
            vec![
                Step::Input(Input::Orbit {
                    yaw_deg: 10.0,
                    pitch_deg: -5.0
                }),
                Step::Input(Input::Zoom(0.5)),
                Step::Input(Input::Key(Key::CycleAa)),
                Step::Wait(3),
                Step::Input(Input::Fly {
                    right: 0.0,
                    up: 1.0,
                    forward: 2.0
                }),
                Step::Input(Input::Pan { right: 0.1, up: 0.0 }),
            ]
        );
        for (text, needle) in [
            ("orbit 1", "line 1: orbit takes 2 numbers"),
            ("\nzoom -1", "line 2: zoom factor"),
            ("fly 0 0 nan", "not a finite number"),
            ("key z", "unknown key"),
            ("jump 3", "unknown command"),
            ("wait -2", "not a frame count"),
        ] {
            let err = parse(text).unwrap_err();
            assert!(err.contains(needle), "{text:?}: {err}");
        }
    }
}

//! The `--script` file: input events at given frame numbers, replayed through the same handlers as the
//! mouse and keyboard, so tests and documentation images come from the real window.
//!
//! One event per line, `#` starts a comment, blank lines are ignored. Frames count from 1 (the first
//! frame drawn); events of frame F are applied before frame F is drawn, a screenshot after it is drawn.
//!
//! ```text
//! FRAME key NAME                      # a key press: a key name of the table in the crate docs
//! FRAME drag BUTTON X0 Y0 X1 Y1 [N]   # press BUTTON (left|middle|right) at pixel (X0, Y0), move in N
//!                                     # equal steps (default 1), one per frame, to (X1, Y1), release
//! FRAME scroll LINES                  # mouse wheel, lines (positive zooms in)
//! FRAME screenshot PATH               # write the window as a PNG after this frame is drawn
//! FRAME quit                          # close the window after this frame
//! ```
//!
//! Pixels count from the window's top-left corner.

use crate::ViewerError;
use crate::state::{Action, Button};
use std::path::{Path, PathBuf};

/// What happens at one frame.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Event {
    Key(Action),
    Press(Button, [f32; 2]),
    Move([f32; 2]),
    Release(Button),
    Scroll(f32),
    Screenshot(PathBuf),
    Quit,
}

/// Events in frame order; a drag is expanded into its press, moves and release.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Script {
    pub events: Vec<(u32, Event)>,
}

impl Script {
    pub(crate) fn load(path: &Path) -> Result<Script, ViewerError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ViewerError::BadInput(format!("{}: {e}", path.display())))?;
        Script::parse(&text).map_err(|e| ViewerError::BadInput(format!("{}: {e}", path.display())))
    }

    pub(crate) fn parse(text: &str) -> Result<Script, String> {
        let mut events = Vec::new();
        for (index, line) in text.lines().enumerate() {
            let line = line.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let at = |problem: String| format!("line {}: {problem}", index + 1);
            let words: Vec<&str> = line.split_whitespace().collect();
            let frame: u32 =
                words[0].parse().map_err(|_| at(format!("`{}` is not a frame number", words[0])))?;
            if frame == 0 {
                return Err(at("frames count from 1".into()));
            }
            let number = |k: usize| -> Result<f32, String> {
                let word = words.get(k).ok_or_else(|| at(format!("`{line}` has too few values")))?;
                word.parse::<f32>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| at(format!("`{word}` is not a number")))
            };
            let arity = |n: usize| -> Result<(), String> {
                if words.len() == n {
                    Ok(())
                } else {
                    Err(at(format!("`{line}`: expected {} values after the frame", n - 1)))
                }
            };
            match words.get(1).copied() {
                Some("key") => {
                    arity(3)?;
                    let action = Action::from_key_name(words[2])
                        .ok_or_else(|| at(format!("unknown key `{}`", words[2])))?;
                    events.push((frame, Event::Key(action)));
                }
                Some("drag") => {
                    if words.len() != 7 && words.len() != 8 {
                        return Err(at(format!("`{line}`: expected drag BUTTON X0 Y0 X1 Y1 [STEPS]")));
                    }
                    let button = Button::from_name(words[2])
                        .ok_or_else(|| at(format!("unknown button `{}` (left, middle, right)", words[2])))?;
                    let from = [number(3)?, number(4)?];
                    let to = [number(5)?, number(6)?];
                    let steps = match words.get(7) {
                        Some(w) => w
                            .parse::<u32>()
                            .ok()
                            .filter(|&n| n > 0)
                            .ok_or_else(|| at(format!("`{w}` is not a step count")))?,
                        None => 1,
                    };
                    events.push((frame, Event::Press(button, from)));
                    for k in 1..=steps {
                        let t = k as f32 / steps as f32;
                        let point = [from[0] + (to[0] - from[0]) * t, from[1] + (to[1] - from[1]) * t];
                        events.push((frame + k - 1, Event::Move(point)));
                    }
                    events.push((frame + steps - 1, Event::Release(button)));
                }
                Some("scroll") => {
                    arity(3)?;
                    events.push((frame, Event::Scroll(number(2)?)));
                }
                Some("screenshot") => {
                    arity(3)?;
                    events.push((frame, Event::Screenshot(PathBuf::from(words[2]))));
                }
                Some("quit") => {
                    arity(2)?;
                    events.push((frame, Event::Quit));
                }
                Some(other) => {
                    return Err(at(format!("unknown event `{other}` (key, drag, scroll, screenshot, quit)")));
                }
                None => return Err(at("a frame number without an event".into())),
            }
        }
        // Stable: events of one frame keep their file order (a drag's press before its moves).
        events.sort_by_key(|(frame, _)| *frame);
        Ok(Script { events })
    }

    /// The events of `frame`, in order.
    pub(crate) fn at(&self, frame: u32) -> impl Iterator<Item = &Event> {
        self.events.iter().filter(move |(f, _)| *f == frame).map(|(_, e)| e)
    }

    /// The last frame with an event (0 for an empty script).
    pub(crate) fn last_frame(&self) -> u32 {
        self.events.last().map(|(f, _)| *f).unwrap_or(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lodbake_render::Shading;

    #[test]
    fn drags_expand_into_press_moves_and_release() {
        let script = Script::parse(
            "# orbit\n3 drag left 100 200 190 200 3\n 2 key 5  # bump\n4 screenshot a.png\n7 quit\n1 scroll -2",
        )
        .unwrap();
        let expected = vec![
            (1, Event::Scroll(-2.0)),
            (2, Event::Key(Action::Shading(Shading::Bump))),
            (3, Event::Press(Button::Left, [100.0, 200.0])),
            (3, Event::Move([130.0, 200.0])),
            (4, Event::Move([160.0, 200.0])),
            (4, Event::Screenshot("a.png".into())),
            (5, Event::Move([190.0, 200.0])),
            (5, Event::Release(Button::Left)),
            (7, Event::Quit),
        ];
        assert_eq!(script.events, expected);
        assert_eq!(script.last_frame(), 7);
        assert_eq!(script.at(4).count(), 2);
    }

    #[test]
    fn mistakes_name_the_line() {
        for (text, message) in [
            ("1 key 5\nx key 5", "line 2: `x` is not a frame number"),
            ("0 key n", "line 1: frames count from 1"),
            ("1 key banana", "line 1: unknown key `banana`"),
            ("1 drag left 1 2 3", "line 1: `1 drag left 1 2 3`: expected drag BUTTON X0 Y0 X1 Y1 [STEPS]"),
            ("1 drag thumb 1 2 3 4", "line 1: unknown button `thumb` (left, middle, right)"),
            ("1 drag left 1 2 3 4 0", "line 1: `0` is not a step count"),
            ("1 scroll NaN", "line 1: `NaN` is not a number"),
            ("1 jump", "line 1: unknown event `jump` (key, drag, scroll, screenshot, quit)"),
        ] {
            assert_eq!(Script::parse(text).unwrap_err(), message);
        }
    }
}

//! Text with subscripts on the figures. In a figure's strings, `_{...}` marks a subscript:
//! `y_{1}`, `u_{f1}`, `x_{r1}`, `K_{y}` (an `_` without a brace is an underscore).
//!
//! A subscript whose every character has a Unicode subscript form that the bundled DejaVu
//! Sans draws (the digits, `+ - = ( )` and `a e h i j k l m n o p r s t u v x`, checked
//! against the font by a test) is written with those characters (`y_{1}` -> `y₁`, `x_{r1}`
//! -> `xᵣ₁`): it stays part of one searchable string in the SVG. Any other (`u_{f}`,
//! `K_{y}`, `K_{d}`: Unicode has no subscript f, y or d) is drawn as a run of its own at
//! [`SUB_SCALE`] of the font size, its baseline lowered by [`SUB_DROP`] of it, in the PNG and
//! in the SVG alike (a `<text>` element of its own).

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::FONT;

/// Font size of a drawn subscript, relative to the text's.
pub const SUB_SCALE: f64 = 0.7;
/// How far a drawn subscript's baseline is lowered, relative to the text's font size.
pub const SUB_DROP: f64 = 0.22;

/// The Unicode subscript of `c`, if DejaVu Sans has it.
fn subscript_char(c: char) -> Option<char> {
    Some(match c {
        '0'..='9' => char::from_u32(0x2080 + (c as u32 - '0' as u32))?,
        '+' => '₊',
        '-' => '₋',
        '=' => '₌',
        '(' => '₍',
        ')' => '₎',
        'a' => 'ₐ',
        'e' => 'ₑ',
        'h' => 'ₕ',
        'i' => 'ᵢ',
        'j' => 'ⱼ',
        'k' => 'ₖ',
        'l' => 'ₗ',
        'm' => 'ₘ',
        'n' => 'ₙ',
        'o' => 'ₒ',
        'p' => 'ₚ',
        'r' => 'ᵣ',
        's' => 'ₛ',
        't' => 'ₜ',
        'u' => 'ᵤ',
        'v' => 'ᵥ',
        'x' => 'ₓ',
        _ => return None,
    })
}

/// A run of text: normal, or a subscript to be drawn smaller and lower.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Span {
    /// Normal text (Unicode subscripts included).
    Text(String),
    /// A subscript without Unicode forms.
    Sub(String),
}

/// The runs of `s` (module documentation); adjacent normal runs are merged.
pub(crate) fn spans(s: &str) -> Vec<Span> {
    let mut out: Vec<Span> = Vec::new();
    let push_text = |out: &mut Vec<Span>, t: &str| match out.last_mut() {
        Some(Span::Text(prev)) => prev.push_str(t),
        _ if t.is_empty() => {}
        _ => out.push(Span::Text(t.to_string())),
    };
    let mut rest = s;
    while let Some(i) = rest.find("_{") {
        let Some(len) = rest[i + 2..].find('}') else {
            break;
        };
        push_text(&mut out, &rest[..i]);
        let group = &rest[i + 2..i + 2 + len];
        match group
            .chars()
            .map(subscript_char)
            .collect::<Option<String>>()
        {
            Some(u) => push_text(&mut out, &u),
            None if group.is_empty() => {}
            None => out.push(Span::Sub(group.to_string())),
        }
        rest = &rest[i + 3 + len..];
    }
    push_text(&mut out, rest);
    out
}

/// `s` as one plain string, for text plotters draws itself (the legend inside a panel) and
/// for `report.md`: Unicode subscripts where they exist, else `_` and the subscript's
/// characters (`u_{f1}` -> `u_f1`).
pub fn plain(s: &str) -> String {
    spans(s)
        .into_iter()
        .map(|sp| match sp {
            Span::Text(t) => t,
            Span::Sub(t) => format!("_{t}"),
        })
        .collect()
}

/// The advance width of the plain run `t` at font size `size` (pixels).
fn width_of<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, t: &str, size: f64) -> i32 {
    let style = TextStyle::from((FONT, size).into_font());
    area.estimate_text_size(t, &style)
        .map_or(0, |(w, _)| w as i32)
}

/// The width and height of `s` drawn at `size` (pixels).
pub(crate) fn text_size<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &str,
    size: f64,
) -> (i32, i32) {
    let width = spans(s)
        .iter()
        .map(|sp| {
            let (t, sz) = match sp {
                Span::Text(t) => (t, size),
                Span::Sub(t) => (t, size * SUB_SCALE),
            };
            width_of(area, t, sz)
        })
        .sum();
    (width, (size / 1.24) as i32)
}

/// Draws `s` at `pos` of `area` with the font size `size`, anchored at `(h, v)` of its box;
/// `up` draws it rotated to read bottom to top (a y-axis description; the anchor then
/// refers to the text's own frame: `h` along the text, `v` across it).
pub(crate) fn draw_text<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &str,
    pos: (i32, i32),
    size: f64,
    (h, v): (HPos, VPos),
    up: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (w, ht) = text_size(area, s, size);
    let along = match h {
        HPos::Left => 0,
        HPos::Center => -w / 2,
        HPos::Right => -w,
    };
    let across = match v {
        VPos::Top => 0,
        VPos::Center => -ht / 2,
        VPos::Bottom => -ht,
    };
    let mut offset = along;
    for sp in spans(s) {
        let (t, sz, drop) = match &sp {
            Span::Text(t) => (t, size, 0.0),
            Span::Sub(t) => (
                t,
                size * SUB_SCALE,
                // the same baseline (at half the size below the top), then lowered
                0.5 * size * (1.0 - SUB_SCALE) + SUB_DROP * size,
            ),
        };
        let font = (FONT, sz).into_font();
        let style = if up {
            font.transform(FontTransform::Rotate270)
        } else {
            font
        };
        let style = TextStyle::from(style).pos(Pos::new(HPos::Left, VPos::Top));
        let down = across + drop.round() as i32;
        let at = if up {
            (pos.0 + down, pos.1 - offset)
        } else {
            (pos.0 + offset, pos.1 + down)
        };
        area.draw(&Text::new(t.clone(), at, style))?;
        offset += width_of(area, t, sz);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subscripts_become_unicode_where_the_font_has_them() {
        assert_eq!(spans("y_{1} (mm)"), vec![Span::Text("y₁ (mm)".into())]);
        assert_eq!(plain("x_{r1}, y_{n2}"), "xᵣ₁, yₙ₂");
        assert_eq!(
            spans("u_{f1} (mm)"),
            vec![
                Span::Text("u".into()),
                Span::Sub("f1".into()),
                Span::Text(" (mm)".into())
            ]
        );
        assert_eq!(plain("K_{y}"), "K_y");
        assert_eq!(plain("u_{f1} of y_{2}"), "u_f1 of y₂");
        // an underscore without braces, an unclosed brace, an empty group: as written
        assert_eq!(plain("a_b"), "a_b");
        assert_eq!(plain("a_{b"), "a_{b");
        assert_eq!(plain("a_{}b"), "ab");
    }

    /// Whether the font's `cmap` (format 4, the Basic Multilingual Plane) maps `c`.
    fn font_has(font: &[u8], c: char) -> bool {
        let u16_at = |o: usize| u16::from_be_bytes([font[o], font[o + 1]]) as usize;
        let u32_at = |o: usize| u32::from_be_bytes(font[o..o + 4].try_into().unwrap()) as usize;
        let tables = u16_at(4);
        let cmap = (0..tables)
            .map(|i| 12 + 16 * i)
            .find(|&r| &font[r..r + 4] == b"cmap")
            .map(|r| u32_at(r + 8))
            .expect("cmap table");
        let c = c as usize;
        for i in 0..u16_at(cmap + 2) {
            let sub = cmap + u32_at(cmap + 4 + 8 * i + 4);
            if u16_at(sub) != 4 {
                continue;
            }
            let seg2 = u16_at(sub + 6);
            let (ends, starts) = (sub + 14, sub + 16 + seg2);
            let (deltas, ranges) = (starts + seg2, starts + 2 * seg2);
            for k in (0..seg2).step_by(2) {
                let (start, end) = (u16_at(starts + k), u16_at(ends + k));
                if c < start || c > end {
                    continue;
                }
                let range = u16_at(ranges + k);
                let glyph = if range == 0 {
                    (c + u16_at(deltas + k)) & 0xFFFF
                } else {
                    let g = u16_at(ranges + k + range + 2 * (c - start));
                    if g == 0 {
                        0
                    } else {
                        (g + u16_at(deltas + k)) & 0xFFFF
                    }
                };
                return glyph != 0;
            }
        }
        false
    }

    #[test]
    fn the_bundled_font_has_every_unicode_subscript_used() {
        let font = super::super::DEJAVU_SANS;
        for c in "0123456789+-=()aehijklmnoprstuvx".chars() {
            let s = subscript_char(c).unwrap();
            assert!(font_has(font, s), "no glyph for {s} (subscript {c})");
        }
        // the parser finds what the font has and not what it lacks
        assert!(font_has(font, 'y') && font_has(font, '²'));
        assert!(!font_has(font, '\u{E000}'));
        for c in "fydbcgqwz".chars() {
            assert_eq!(subscript_char(c), None, "{c}");
        }
    }
}

//! Legends laid out for their content: each label measured in the picture's font, the
//! panel as wide as its longest label (up to [`MAX_LABEL`], past which a label is shortened
//! in the middle) and as many columns as its height needs, so that no text leaves the
//! picture; and colours distinct for every pair a picture shows, however many.

use super::{draw_error, text, PALETTE};
use crate::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

/// The size of a legend's labels.
const LABEL_SIZE: f64 = 13.0;
/// Pixels from one row to the next.
const ROW: i32 = 22;
/// The widest a label may be; a longer one keeps its start and end around an ellipsis.
pub(crate) const MAX_LABEL: u32 = 420;
/// Room for the swatch before a label, and after it before the next column.
const SWATCH: i32 = 28;
const GAP: i32 = 16;
/// Room above the first row, for the title.
const TOP: i32 = 50;

/// What stands before a legend's label.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Mark {
    /// A filled square.
    Swatch(RGBColor),
    /// A line (a path).
    Line(RGBColor),
    /// A filled circle (a start).
    Dot(RGBColor),
    /// A cross (a goal).
    Cross(RGBColor),
    /// Nothing: a line of text.
    Text,
}

/// A legend, laid out.
pub(crate) struct Legend {
    title: String,
    items: Vec<(Mark, String)>,
    rows: usize,
    column_width: i32,
    /// Its size (pixels).
    pub width: u32,
    pub height: u32,
}

/// The width (pixels) of `s` at `size` in the pictures' font.
pub(crate) fn text_width(s: &str, size: f64) -> u32 {
    text(size).font.box_size(s).map(|(w, _)| w).unwrap_or(0)
}

/// `s` shortened in the middle to fit `width` at `size` (whole when it fits).
pub(crate) fn fit(s: &str, size: f64, width: u32) -> String {
    if text_width(s, size) <= width {
        return s.to_string();
    }
    let chars: Vec<char> = s.chars().collect();
    let mut keep = chars.len();
    while keep > 2 {
        keep -= 1;
        let (head, tail) = (keep.div_ceil(2), keep / 2);
        let shorter: String = chars[..head]
            .iter()
            .chain(['…'].iter())
            .chain(chars[chars.len() - tail..].iter())
            .collect();
        if text_width(&shorter, size) <= width {
            return shorter;
        }
    }
    "…".into()
}

/// `n` colours, all different: the palette, then hues spread round the circle at two
/// lightnesses for the rest.
pub(crate) fn distinct_colours(n: usize) -> Vec<RGBColor> {
    let mut out: Vec<RGBColor> = PALETTE
        .iter()
        .take(n)
        .map(|&(r, g, b)| RGBColor(r, g, b))
        .collect();
    let rest = n.saturating_sub(out.len());
    for k in 0..rest {
        let hue = (k as f64 * 0.618_033_988_75).fract();
        let lightness = if k % 2 == 0 { 0.45 } else { 0.68 };
        let c = HSLColor(hue, 0.7, lightness).to_backend_color().rgb;
        let mut colour = RGBColor(c.0, c.1, c.2);
        // Rounding may land two hues on one colour: nudge until it is new.
        while out.contains(&colour) {
            colour = RGBColor(colour.0, colour.1, colour.2.wrapping_add(1));
        }
        out.push(colour);
    }
    out
}

impl Legend {
    /// Lays out `items` under `title` in columns of at most `max_height` pixels.
    pub(crate) fn new(title: &str, items: Vec<(Mark, String)>, max_height: u32) -> Legend {
        let items: Vec<(Mark, String)> = items
            .into_iter()
            .map(|(m, label)| (m, fit(&label, LABEL_SIZE, MAX_LABEL)))
            .collect();
        let widest = items
            .iter()
            .map(|(_, l)| text_width(l, LABEL_SIZE))
            .chain([text_width(title, 15.0)])
            .max()
            .unwrap_or(0) as i32;
        let column_width = SWATCH + widest + GAP;
        let rows = (((max_height as i32 - TOP - 10) / ROW).max(1) as usize).min(items.len().max(1));
        let columns = items.len().div_ceil(rows).max(1);
        Legend {
            title: title.to_string(),
            rows,
            column_width,
            width: (10 + column_width * columns as i32) as u32,
            height: (TOP + ROW * rows as i32 + 10) as u32,
            items,
        }
    }

    /// Where each label's text lies (`x0, y0, x1, y1`, legend coordinates): what a test
    /// holds inside the picture.
    pub(crate) fn text_boxes(&self) -> Vec<(String, [i32; 4])> {
        let mut out = vec![(
            self.title.clone(),
            [
                10,
                TOP - 28,
                10 + text_width(&self.title, 15.0) as i32,
                TOP - 12,
            ],
        )];
        for (k, (mark, label)) in self.items.iter().enumerate() {
            let (x, y) = self.at(k);
            let x = if *mark == Mark::Text { x } else { x + SWATCH };
            out.push((
                label.clone(),
                [x, y, x + text_width(label, LABEL_SIZE) as i32, y + 16],
            ));
        }
        out
    }

    fn at(&self, k: usize) -> (i32, i32) {
        let (column, row) = (k / self.rows, k % self.rows);
        (
            10 + column as i32 * self.column_width,
            TOP + row as i32 * ROW,
        )
    }

    /// Draws the legend with its top left corner at `origin` of `area`.
    pub(crate) fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        origin: (i32, i32),
    ) -> Result<()> {
        let (ox, oy) = origin;
        area.draw_text(&self.title, &text(15.0), (ox + 10, oy + TOP - 28))
            .map_err(draw_error)?;
        for (k, (mark, label)) in self.items.iter().enumerate() {
            let (x, y) = self.at(k);
            let (x, y) = (ox + x, oy + y);
            match *mark {
                Mark::Swatch(c) => {
                    area.draw(&Rectangle::new([(x, y), (x + 20, y + 16)], c.filled()))
                        .map_err(draw_error)?;
                    area.draw(&Rectangle::new(
                        [(x, y), (x + 20, y + 16)],
                        BLACK.stroke_width(1),
                    ))
                    .map_err(draw_error)?;
                }
                Mark::Line(c) => area
                    .draw(&PathElement::new(
                        vec![(x, y + 8), (x + 20, y + 8)],
                        c.stroke_width(3),
                    ))
                    .map_err(draw_error)?,
                Mark::Dot(c) => area
                    .draw(&Circle::new((x + 10, y + 8), 7, c.filled()))
                    .map_err(draw_error)?,
                Mark::Cross(c) => area
                    .draw(&plotters::element::Cross::new(
                        (x + 10, y + 8),
                        7,
                        c.stroke_width(4),
                    ))
                    .map_err(draw_error)?,
                Mark::Text => {}
            }
            let x = if *mark == Mark::Text { x } else { x + SWATCH };
            area.draw_text(label, &text(LABEL_SIZE), (x, y + 1))
                .map_err(draw_error)?;
        }
        Ok(())
    }
}

/// A title that fits `width` pixels: its font shrunk from `size` down to 11, then
/// shortened in the middle; and the size it is drawn at.
pub(crate) fn fitted_title(title: &str, size: f64, width: u32) -> (String, f64) {
    let mut s = size;
    while s > 11.0 && text_width(title, s) > width {
        s -= 1.0;
    }
    (fit(title, s, width), s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Many long pair names: every label inside the legend's box, no two colours alike, and
    /// a name too long for any picture shortened, not cut off.
    #[test]
    fn legends_keep_their_text_inside_and_their_colours_apart() {
        let colours = distinct_colours(120);
        for (k, c) in colours.iter().enumerate() {
            assert!(!colours[..k].contains(c), "colour {k} repeats");
        }
        let mut items: Vec<(Mark, String)> = (0..120)
            .map(|k| {
                (
                    Mark::Swatch(colours[k]),
                    format!("left_wrist_3_link_{k}--right_forearm_link_{k}"),
                )
            })
            .collect();
        items.push((Mark::Text, "x".repeat(200)));
        let legend = Legend::new("blocked by", items, 760);
        assert!(legend.height <= 760, "{}", legend.height);
        for (label, [x0, y0, x1, y1]) in legend.text_boxes() {
            assert!(
                x0 >= 0 && y0 >= 0 && x1 <= legend.width as i32 && y1 <= legend.height as i32,
                "{label} at {x0},{y0}..{x1},{y1} leaves {}x{}",
                legend.width,
                legend.height
            );
        }
        assert!(legend.text_boxes().iter().any(|(l, _)| l.contains('…')));
        let (title, size) = fitted_title(&"a_long_joint x ".repeat(20), 18.0, 600);
        assert!(text_width(&title, size) <= 600 && size >= 11.0);
    }
}

#[cfg(test)]
mod measured {
    use super::*;

    /// The measured width is the drawn width: the rightmost inked pixel of a label drawn
    /// at x = 0 lies within its measure.
    #[test]
    fn text_widths_hold_what_is_drawn() {
        for (s, size) in [
            ("blocked by", 15.0),
            ("left_wrist_3_link--right_forearm_link", 13.0),
        ] {
            let mut canvas = super::super::Canvas::new(800, 40);
            canvas
                .draw(|root| root.draw_text(s, &text(size), (0, 5)).map_err(draw_error))
                .unwrap();
            let inked = (0..800usize)
                .filter(|&x| (0..40usize).any(|y| canvas.rgb[(y * 800 + x) * 3] < 128))
                .max()
                .unwrap();
            assert!(
                inked as u32 <= text_width(s, size),
                "{s}: inked to {inked}, measured {}",
                text_width(s, size)
            );
        }
    }
}

//! Pictures of a coordination ([`crate::coordinate`]): the coordination diagram of a robot
//! pair (one path's time against the other's, the C-obstacle coloured by the body pair that
//! blocks it, the schedule drawn through it with its waits marked) and the timeline of every
//! robot (moving, waiting, and for whom).

use super::{colour, draw_error, save_vector, text, tick, vector_svg, Vector};
use crate::coordinate::{Coordination, CoordinationSpace, Interlock, Schedule};
use crate::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Waits, drawn in the diagram and the timeline.
const WAIT: RGBColor = RGBColor(230, 120, 20);
/// Moving, in the timeline.
const MOVING: RGBColor = RGBColor(60, 110, 180);
/// A robot blocked alone (by the fixed scene or itself) in a diagram.
const ALONE: RGBColor = RGBColor(150, 150, 150);

struct Diagram<'a> {
    c: &'a Coordination,
    space: &'a CoordinationSpace,
    schedule: &'a Schedule,
    a: usize,
    b: usize,
}

/// Draws the coordination diagram of robots `a` and `b` (either order) into `out` (PNG or
/// SVG).
pub fn coordination_diagram(
    c: &Coordination,
    space: &CoordinationSpace,
    schedule: &Schedule,
    a: usize,
    b: usize,
    out: &Path,
) -> Result<()> {
    save_vector(out, &Diagram::new(c, space, schedule, a, b))
}

/// [`coordination_diagram`] as SVG text, for the page.
pub fn coordination_diagram_svg(
    c: &Coordination,
    space: &CoordinationSpace,
    schedule: &Schedule,
    a: usize,
    b: usize,
) -> Result<String> {
    vector_svg(&Diagram::new(c, space, schedule, a, b))
}

/// Writes every robot pair's diagram (`diagram-A--B.png`) and the timeline (`timeline.png`)
/// into directory `out`: the pictures of a plan directory.
pub fn coordination_pictures(
    c: &Coordination,
    space: &CoordinationSpace,
    schedule: &Schedule,
    interlocks: &[Interlock],
    out: &Path,
) -> Result<()> {
    for &((a, b), _) in &space.pairs {
        let name = format!("diagram-{}--{}.png", c.robots[a].name, c.robots[b].name);
        coordination_diagram(c, space, schedule, a, b, &out.join(name))?;
    }
    timeline(c, schedule, interlocks, &out.join("timeline.png"))
}

impl<'a> Diagram<'a> {
    fn new(
        c: &'a Coordination,
        space: &'a CoordinationSpace,
        schedule: &'a Schedule,
        a: usize,
        b: usize,
    ) -> Diagram<'a> {
        Diagram {
            c,
            space,
            schedule,
            a: a.min(b),
            b: a.max(b),
        }
    }
}

impl Vector for Diagram<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 760)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        root.fill(&WHITE).map_err(draw_error)?;
        let (c, space, a, b) = (self.c, self.space, self.a, self.b);
        let dt = c.dt;
        let (ra, rb) = (&c.robots[a], &c.robots[b]);
        let (width, height) = (space.slots[a] as f64 * dt, space.slots[b] as f64 * dt);
        let (plot, side) = root.split_horizontally(680);
        let mut chart = ChartBuilder::on(&plot)
            .caption(
                format!("coordination of {} and {}", ra.name, rb.name),
                text(18.0),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..width, 0.0..height)
            .map_err(draw_error)?;
        chart
            .configure_mesh()
            .x_desc(format!("{} along its path (s at top speed)", ra.name))
            .y_desc(format!("{} along its path (s)", rb.name))
            .label_style(text(13.0))
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .axis_desc_style(text(15.0))
            .light_line_style(RGBColor(240, 240, 240))
            .draw()
            .map_err(draw_error)?;
        let k = space
            .pairs
            .iter()
            .position(|(key, _)| *key == (a, b))
            .expect("every robot pair has a factor");
        let labels = &space.labels[k];
        // The body pairs of this diagram, each a colour of its own.
        let mut present: Vec<u32> = labels.iter().copied().filter(|&l| l > 0).collect();
        present.sort_unstable();
        present.dedup();
        let columns = space.slots[b];
        let cell = |i: usize, j: usize| {
            [
                (i as f64 * dt, j as f64 * dt),
                ((i + 1) as f64 * dt, (j + 1) as f64 * dt),
            ]
        };
        chart
            .draw_series(
                labels
                    .iter()
                    .enumerate()
                    .filter(|(_, &l)| l > 0)
                    .map(|(n, &l)| {
                        let shade = colour(present.binary_search(&l).unwrap_or(0));
                        Rectangle::new(cell(n / columns, n % columns), shade.filled())
                    }),
            )
            .map_err(draw_error)?;
        let alone = |robot: usize| {
            space.alone[robot]
                .iter()
                .enumerate()
                .filter(|(_, &x)| x == 1)
        };
        chart
            .draw_series(alone(a).map(|(i, _)| {
                Rectangle::new(
                    [(i as f64 * dt, 0.0), ((i + 1) as f64 * dt, height)],
                    ALONE.mix(0.6).filled(),
                )
            }))
            .map_err(draw_error)?;
        chart
            .draw_series(alone(b).map(|(j, _)| {
                Rectangle::new(
                    [(0.0, j as f64 * dt), (width, (j + 1) as f64 * dt)],
                    ALONE.mix(0.6).filled(),
                )
            }))
            .map_err(draw_error)?;
        let point = |p: &Vec<usize>| (p[a] as f64 * dt, p[b] as f64 * dt);
        chart
            .draw_series(LineSeries::new(
                self.schedule.positions.iter().map(point),
                BLACK.stroke_width(2),
            ))
            .map_err(draw_error)?;
        // A wait: a slot in which one of the two stays while the other goes on.
        let waits = self.schedule.positions.windows(2).filter(|w| {
            let (da, db) = (w[1][a] - w[0][a], w[1][b] - w[0][b]);
            (da == 0 && w[0][a] < space.slots[a] && db == 1)
                || (db == 0 && w[0][b] < space.slots[b] && da == 1)
        });
        chart
            .draw_series(waits.map(|w| Circle::new(point(&w[0]), 3, WAIT.filled())))
            .map_err(draw_error)?;
        // The key: each body pair's colour and name, then the schedule and its waits.
        let mut y = 60;
        let entry = |y: i32, shade: ShapeStyle, name: &str| -> Result<()> {
            side.draw(&Rectangle::new([(10, y), (24, y + 14)], shade))
                .map_err(draw_error)?;
            side.draw(&Text::new(name.to_string(), (30, y), text(12.0)))
                .map_err(draw_error)
        };
        for (n, &l) in present.iter().enumerate() {
            let name = c.scene.pair_name(l as usize - 1);
            entry(y, colour(n).filled(), &format!("{}--{}", name.a, name.b))?;
            y += 20;
        }
        if space.alone[a].contains(&1) || space.alone[b].contains(&1) {
            entry(y, ALONE.mix(0.6).filled(), "blocked alone")?;
            y += 20;
        }
        entry(y, BLACK.filled(), "schedule")?;
        entry(y + 20, WAIT.filled(), "a wait")?;
        Ok(())
    }
}

struct Timeline<'a> {
    c: &'a Coordination,
    schedule: &'a Schedule,
    interlocks: &'a [Interlock],
}

/// Draws every robot's timeline of `schedule` into `out` (PNG or SVG): moving, waiting,
/// and whom each wait is for.
pub fn timeline(
    c: &Coordination,
    schedule: &Schedule,
    interlocks: &[Interlock],
    out: &Path,
) -> Result<()> {
    save_vector(
        out,
        &Timeline {
            c,
            schedule,
            interlocks,
        },
    )
}

/// [`timeline`] as SVG text, for the page.
pub fn timeline_svg(
    c: &Coordination,
    schedule: &Schedule,
    interlocks: &[Interlock],
) -> Result<String> {
    vector_svg(&Timeline {
        c,
        schedule,
        interlocks,
    })
}

impl Vector for Timeline<'_> {
    fn size(&self) -> (u32, u32) {
        (1100, 110 + 44 * self.c.robots.len() as u32)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        root.fill(&WHITE).map_err(draw_error)?;
        let (c, s) = (self.c, self.schedule);
        let n = c.robots.len();
        let end = (s.positions.len() - 1) as f64 * s.dt;
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!(
                    "schedule: makespan {:.2} s (blue: moving, orange: waiting)",
                    s.makespan(c)
                ),
                text(18.0),
            )
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(90)
            // Rows centred on whole numbers, where the labels' ticks fall.
            .build_cartesian_2d(0.0..end.max(1e-9), -0.5..n as f64 - 0.5)
            .map_err(draw_error)?;
        let names: Vec<String> = c.robots.iter().map(|r| r.name.clone()).collect();
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .label_style(text(13.0))
            .x_label_formatter(&tick)
            .y_labels(n)
            .y_label_formatter(&|y: &f64| {
                let k = y.round();
                if (y - k).abs() > 1e-6 || k < 0.0 {
                    return String::new();
                }
                names
                    .get(n.saturating_sub(k as usize + 1))
                    .cloned()
                    .unwrap_or_default()
            })
            .disable_y_mesh()
            .axis_desc_style(text(15.0))
            .draw()
            .map_err(draw_error)?;
        for (k, robot) in c.robots.iter().enumerate() {
            let row = (n - 1 - k) as f64;
            let bars = s.positions.windows(2).enumerate().filter_map(|(slot, w)| {
                let shade = if w[1][k] > w[0][k] {
                    MOVING
                } else if w[0][k] < robot.slots {
                    WAIT
                } else {
                    return None;
                };
                Some(Rectangle::new(
                    [
                        (slot as f64 * s.dt, row - 0.3),
                        ((slot + 1) as f64 * s.dt, row + 0.3),
                    ],
                    shade.filled(),
                ))
            });
            chart.draw_series(bars).map_err(draw_error)?;
            for lock in self.interlocks.iter().filter(|l| l.waits == robot.name) {
                if let Some(other) = &lock.for_robot {
                    if lock.to - lock.from >= 3.0 * s.dt {
                        chart
                            .draw_series(std::iter::once(Text::new(
                                format!("waits for {other}"),
                                (lock.from + s.dt * 0.3, row + 0.12),
                                text(11.0),
                            )))
                            .map_err(draw_error)?;
                    }
                }
            }
        }
        Ok(())
    }
}

//! Motion profiles: a path time-parameterised with per-axis velocity and acceleration limits,
//! and the grid sweep itself laid out in time ([`sweep_profile`], the paper's Fig. 12).
//!
//! The path's straight runs (consecutive moves in one direction merged) are driven one after
//! another, each from rest to rest with a trapezoidal profile that all axes share: position
//! `p0 + d * s(t)`, where `s` rises from 0 to 1 as fast as the tightest axis allows
//! (`|d_k| s' <= v_k`, `|d_k| s'' <= a_k`). Axes start and stop together, so the motion
//! follows the path's straight segments exactly — the ones the planner checked.

/// A time-parameterised path.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Sample times (s), from 0.
    pub times: Vec<f64>,
    /// Positions per sample (task units), axes in task order.
    pub positions: Vec<Vec<f64>>,
}

/// A rest-to-rest trapezoid over distance 1: (time to cruise, cruise time, peak speed).
pub(crate) fn trapezoid(v: f64, a: f64) -> (f64, f64, f64) {
    let ramp = v / a;
    if a * ramp * ramp >= 1.0 {
        // Never reaches v: a triangle.
        let t = (1.0 / a).sqrt();
        (t, 0.0, a * t)
    } else {
        (ramp, (1.0 - a * ramp * ramp) / v, v)
    }
}

pub(crate) fn s_at(t: f64, (ramp, cruise, peak): (f64, f64, f64)) -> f64 {
    let a = peak / ramp;
    if t <= ramp {
        0.5 * a * t * t
    } else if t <= ramp + cruise {
        0.5 * a * ramp * ramp + peak * (t - ramp)
    } else {
        let left = (2.0 * ramp + cruise - t).max(0.0);
        1.0 - 0.5 * a * left * left
    }
}

/// Merges consecutive moves with the same direction, so that straight runs are driven in
/// one go.
fn straight_runs(path: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let mut runs: Vec<Vec<f64>> = path.iter().take(1).cloned().collect();
    for w in path.windows(2) {
        let d: Vec<f64> = w[0].iter().zip(&w[1]).map(|(a, b)| b - a).collect();
        if runs.len() >= 2 {
            let n = runs.len();
            let last: Vec<f64> = runs[n - 2]
                .iter()
                .zip(&runs[n - 1])
                .map(|(a, b)| b - a)
                .collect();
            let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
            let dot: f64 = d.iter().zip(&last).map(|(x, y)| x * y).sum();
            if (dot - norm(&d) * norm(&last)).abs() <= 1e-9 * (1.0 + dot.abs()) {
                runs[n - 1] = w[1].clone();
                continue;
            }
        }
        if d.iter().any(|x| x.abs() > 0.0) {
            runs.push(w[1].clone());
        }
    }
    runs
}

/// The most samples a profile holds: 2·10^6 rows of a 6-axis profile are 112 MB. With an
/// acceleration limit of 1e-300 a move lasts 10^150 s, and its samples at any `dt` would
/// take all memory (6 GB before it was estimated).
pub const MAX_PROFILE_SAMPLES: u64 = 2_000_000;

/// Time-parameterises `path` (task units; circular axes already unwrapped, so that each move
/// is the one meant) with speed limits `speeds` and acceleration limits `accels` per axis,
/// sampled every `dt` seconds (the end of every run is sampled too). Its samples are counted
/// before any is made: more than [`MAX_PROFILE_SAMPLES`] are refused, with the duration.
pub fn time_parameterize(
    path: &[Vec<f64>],
    speeds: &[f64],
    accels: &[f64],
    dt: f64,
) -> crate::Result<Profile> {
    let runs = straight_runs(path);
    // Per move: its displacement, its trapezoid and its duration.
    type Move = (Vec<f64>, (f64, f64, f64), f64);
    let moves: Vec<Move> = runs
        .windows(2)
        .map(|w| {
            let d: Vec<f64> = w[0].iter().zip(&w[1]).map(|(a, b)| b - a).collect();
            let limit = |limits: &[f64]| {
                d.iter()
                    .zip(limits)
                    .filter(|(x, _)| x.abs() > 0.0)
                    .map(|(x, l)| l / x.abs())
                    .fold(f64::INFINITY, f64::min)
            };
            let shape = trapezoid(limit(speeds), limit(accels));
            let duration = 2.0 * shape.0 + shape.1;
            (d, shape, duration)
        })
        .collect();
    let total: f64 = moves.iter().map(|m| (m.2 / dt).ceil().max(1.0)).sum();
    // NaN (an infinite move at a zero dt cannot arise, but a NaN limit would) is refused too.
    if total.is_nan() || total > MAX_PROFILE_SAMPLES as f64 {
        let seconds: f64 = moves.iter().map(|m| m.2).sum();
        return Err(crate::Error::TooLarge {
            what: "the motion profile".into(),
            estimate: format!("{total:.3e} samples ({seconds:.3e} s at dt {dt} s)"),
            limit: format!("{MAX_PROFILE_SAMPLES} samples"),
            advice:
                "raise the acceleration and speed limits (--max-accel, --max-speed, the task's \
                     joint_limits) or dt"
                    .into(),
        });
    }
    let mut times = vec![0.0];
    let mut positions: Vec<Vec<f64>> = runs.iter().take(1).cloned().collect();
    let mut clock = 0.0;
    for (start, (d, shape, duration)) in runs.iter().zip(moves) {
        let samples = ((duration / dt).ceil() as usize).max(1);
        for i in 1..=samples {
            let t = duration * i as f64 / samples as f64;
            let s = if i == samples { 1.0 } else { s_at(t, shape) };
            times.push(clock + t);
            positions.push(start.iter().zip(&d).map(|(p, x)| p + x * s).collect());
        }
        clock += duration;
    }
    Ok(Profile { times, positions })
}

/// How [`blended`] timed a path's corners.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlendReport {
    /// Corners passed without stopping, each blend's box shown clear.
    pub blended: usize,
    /// Corners where the motion stops, since no blend's box could be shown clear.
    pub stopped: usize,
    /// The duration (s).
    pub seconds: f64,
    /// The duration of driving the straight runs one after another from rest to rest
    /// ([`time_parameterize`]).
    pub rest_to_rest_seconds: f64,
}

/// How many times the approach to a corner is slowed (halving its speed, which shrinks the
/// blend's box fourfold) before the motion stops at the corner instead.
const BLEND_TRIES: usize = 4;

/// The farthest an approach to a corner starts: this share of each run beside it, from
/// the corner.
const APPROACH_SHARE: f64 = 0.45;

/// Time-parameterises `path` as [`time_parameterize`] does, within the same limits, but
/// without stopping at its corners where that is shown safe: each straight run is driven at
/// a constant velocity, and at a corner the velocity changes from one run's to the next at
/// constant acceleration (linear segments with parabolic blends through via points).
///
/// A blend leaves the certified straight motions: it is the quadratic Bezier curve from the
/// point where it leaves one run to the point where it joins the next, with the corner as
/// its control point, so it stays within `r_k = b/2 max(|v_in,k|, |v_out,k|)` of the corner
/// on every axis `k` (`b` the blend's duration). `corner_clear(corner, r)` must show every
/// configuration of that box free ([`crate::verify::Certifier::box_clear`]). Where it does
/// not, the ends of the runs beside the corner are driven slower (at most
/// `APPROACH_SHARE` of them), halving their speed up to `BLEND_TRIES` times (the changes of speed on the way
/// in and out are along the runs, on the path), and then the motion stops at the corner, as
/// the rest-to-rest profile does. Everything else is part of the path's own motions, so
/// every configuration of the profile is certified. It starts and ends at rest, and it is
/// never slower than the rest-to-rest profile (which it then is).
pub fn blended(
    path: &[Vec<f64>],
    speeds: &[f64],
    accels: &[f64],
    dt: f64,
    corner_clear: &(dyn Fn(&[f64], &[f64]) -> bool + Sync),
) -> crate::Result<(Profile, BlendReport)> {
    let rest_to_rest = time_parameterize(path, speeds, accels, dt)?;
    let rest_to_rest_seconds = rest_to_rest.times.last().copied().unwrap_or(0.0);
    let runs = straight_runs(path);
    let corners = runs.len().saturating_sub(2);
    let stopping = BlendReport {
        blended: 0,
        stopped: corners,
        seconds: rest_to_rest_seconds,
        rest_to_rest_seconds,
    };
    if runs.len() < 3 {
        return Ok((rest_to_rest, stopping));
    }
    let mut timing = Timing::new(runs, speeds, accels);
    if !timing.settle(corner_clear) {
        return Ok((rest_to_rest, stopping));
    }
    // A corner passed slowly can take longer than a stop: each is tried as a stop, and
    // kept so where that is faster.
    for j in 0..timing.points.len() {
        if !matches!(timing.kinds[j], Via::Corner { tries } if tries > 0) {
            continue;
        }
        let mut stopped = timing.clone();
        stopped.stop(j);
        if stopped.settle(corner_clear) && stopped.seconds() < timing.seconds() {
            timing = stopped;
        }
    }
    let stopped = timing.kinds.iter().filter(|k| **k == Via::Stop).count();
    if stopped == corners {
        return Ok((rest_to_rest, stopping));
    }
    let knots = timing.knots();
    let profile = timing.sample(&knots, dt)?;
    let seconds = profile.times.last().copied().unwrap_or(0.0);
    if seconds >= rest_to_rest_seconds {
        return Ok((rest_to_rest, stopping));
    }
    let report = BlendReport {
        blended: corners - stopped,
        stopped,
        seconds,
        rest_to_rest_seconds,
    };
    Ok((profile, report))
}

/// What a point of a blended profile's polyline is.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Via {
    /// The start or the end, at rest.
    End,
    /// A corner of the path passed without stopping; from its first slowing on, between
    /// two approaches, slowed `tries` times.
    Corner { tries: usize },
    /// A corner where the motion stops.
    Stop,
    /// Where the approach to a corner starts or ends, on a straight run.
    Approach,
}

/// A via point of a blended profile: where the velocity changes from `v_in` to `v_out` at
/// constant acceleration over `blend` seconds, centred on the time the straight runs would
/// meet at `point`.
struct Knot {
    point: Vec<f64>,
    v_in: Vec<f64>,
    v_out: Vec<f64>,
    blend: f64,
    /// The duration of the run after it (a stop's dwell between its two knots: none).
    duration: f64,
    /// The point's index, for a blend that leaves the path (a corner passed).
    corner: Option<usize>,
    /// Whether the run after it is a stop's dwell, no run of the path.
    dwell: bool,
}

impl Knot {
    /// How far the blend strays from `point` on each axis.
    fn radii(&self) -> Vec<f64> {
        self.v_in
            .iter()
            .zip(&self.v_out)
            .map(|(a, b)| self.blend / 2.0 * a.abs().max(b.abs()))
            .collect()
    }
}

/// What [`blended`] settles: the polyline's points (the path's corners and the approaches
/// to them), how much slower than its fastest each run between them is driven, and which
/// corners are stops.
#[derive(Clone)]
struct Timing<'a> {
    points: Vec<Vec<f64>>,
    kinds: Vec<Via>,
    slower: Vec<f64>,
    speeds: &'a [f64],
    accels: &'a [f64],
}

impl<'a> Timing<'a> {
    fn new(points: Vec<Vec<f64>>, speeds: &'a [f64], accels: &'a [f64]) -> Self {
        let last = points.len() - 1;
        Timing {
            kinds: (0..points.len())
                .map(|j| {
                    if j == 0 || j == last {
                        Via::End
                    } else {
                        Via::Corner { tries: 0 }
                    }
                })
                .collect(),
            slower: vec![1.0; last],
            points,
            speeds,
            accels,
        }
    }

    /// Slows runs and treats unclear corners until every run fits its blends and every
    /// corner passed has its box shown clear; whether that was reached.
    fn settle(&mut self, corner_clear: &(dyn Fn(&[f64], &[f64]) -> bool + Sync)) -> bool {
        // Each round slows a run (once per run by its shortfall, again after its neighbours
        // change) or treats an unclear corner (an approach, BLEND_TRIES slowings, a stop).
        let budget = self.points.len() * (BLEND_TRIES + 3) * 16;
        for _ in 0..budget {
            let knots = self.knots();
            if self.slow_short_runs(&knots) {
                continue;
            }
            let unclear = knots
                .iter()
                .find(|k| k.corner.is_some() && !corner_clear(&k.point, &k.radii()));
            match unclear.and_then(|k| k.corner) {
                None => return true,
                Some(j) => self.treat_unclear(j),
            }
        }
        false
    }

    /// The duration of the profile the knots make.
    fn seconds(&self) -> f64 {
        let knots = self.knots();
        let first = knots.first().map_or(0.0, |k| k.blend / 2.0);
        let last = knots.last().map_or(0.0, |k| k.blend / 2.0);
        first + knots.iter().map(|k| k.duration).sum::<f64>() + last
    }

    /// Makes corner `j` a stop, its approaches (if any) at full speed again.
    fn stop(&mut self, j: usize) {
        self.kinds[j] = Via::Stop;
        self.slower[j - 1] = 1.0;
        self.slower[j] = 1.0;
    }

    /// The velocity of run `k`, from point `k` to `k + 1`.
    fn velocity(&self, k: usize) -> Vec<f64> {
        let duration = self.duration(k);
        self.points[k]
            .iter()
            .zip(&self.points[k + 1])
            .map(|(a, b)| (b - a) / duration)
            .collect()
    }

    fn duration(&self, k: usize) -> f64 {
        let fastest = self.points[k]
            .iter()
            .zip(&self.points[k + 1])
            .zip(self.speeds)
            .map(|((a, b), v)| (b - a).abs() / v)
            .fold(0.0, f64::max);
        fastest * self.slower[k]
    }

    fn blend_time(&self, v_in: &[f64], v_out: &[f64]) -> f64 {
        v_in.iter()
            .zip(v_out)
            .zip(self.accels)
            .map(|((a, b), acc)| (b - a).abs() / acc)
            .fold(0.0, f64::max)
    }

    /// The knots: one per point, two at a stop (to rest and from it, with a dwell of no
    /// length between).
    fn knots(&self) -> Vec<Knot> {
        let last = self.points.len() - 1;
        let zero = vec![0.0; self.points[0].len()];
        let mut knots = Vec::with_capacity(self.points.len() + 2);
        for (j, point) in self.points.iter().enumerate() {
            let v_in = if j == 0 {
                zero.clone()
            } else {
                self.velocity(j - 1)
            };
            let (v_out, duration) = if j == last {
                (zero.clone(), 0.0)
            } else {
                (self.velocity(j), self.duration(j))
            };
            let knot = |v_in: Vec<f64>, v_out: Vec<f64>, duration, corner, dwell| Knot {
                blend: self.blend_time(&v_in, &v_out),
                point: point.clone(),
                v_in,
                v_out,
                duration,
                corner,
                dwell,
            };
            match self.kinds[j] {
                Via::Stop => {
                    let mut to_rest = knot(v_in, zero.clone(), 0.0, None, true);
                    let from_rest = knot(zero.clone(), v_out, duration, None, false);
                    to_rest.duration = (to_rest.blend + from_rest.blend) / 2.0;
                    knots.push(to_rest);
                    knots.push(from_rest);
                }
                Via::Corner { .. } => knots.push(knot(v_in, v_out, duration, Some(j), false)),
                // The ends and the approaches change speed along a run: on the path.
                Via::End | Via::Approach => knots.push(knot(v_in, v_out, duration, None, false)),
            }
        }
        knots
    }

    /// Slows every run too short for the blends at its two ends; whether any was.
    fn slow_short_runs(&mut self, knots: &[Knot]) -> bool {
        let mut run = 0;
        let mut changed = false;
        for pair in knots.windows(2) {
            if pair[0].dwell {
                continue;
            }
            let need = (pair[0].blend + pair[1].blend) / 2.0;
            if need > pair[0].duration * (1.0 + 1e-12) {
                self.slower[run] *= need / pair[0].duration * 1.01;
                changed = true;
            }
            run += 1;
        }
        changed
    }

    /// The next remedy for corner `j`, whose blend's box is not shown clear: approaches at
    /// half speed, slower approaches, then a stop (the approaches at full speed again).
    fn treat_unclear(&mut self, j: usize) {
        let Via::Corner { tries } = self.kinds[j] else {
            return;
        };
        if tries == 0 {
            // Runs j-1 and j become four: the two beside the corner are its approaches,
            // placed by `place_approaches`.
            self.points.insert(j + 1, self.points[j].clone());
            self.points.insert(j, self.points[j].clone());
            self.kinds.insert(j + 1, Via::Approach);
            self.kinds.insert(j, Via::Approach);
            let (left, right) = (self.slower[j - 1], self.slower[j]);
            self.slower.splice(j - 1..=j, [left, 2.0, 2.0, right]);
            self.kinds[j + 1] = Via::Corner { tries: 1 };
            self.place_approaches(j + 1);
        } else if tries < BLEND_TRIES {
            self.kinds[j] = Via::Corner { tries: tries + 1 };
            self.slower[j - 1] *= 2.0;
            self.slower[j] *= 2.0;
            self.place_approaches(j);
        } else {
            self.stop(j);
        }
    }

    /// Places the approaches to corner `j` (points `j - 1` and `j + 1`) on the lines to the
    /// points beyond them, as near the corner as the change to the approach speed and the
    /// corner's blend allow: the distance to slow from `u` to `u_s` at the run's
    /// acceleration `a`, `(u^2 - u_s^2) / 2a`, and half a blend turning `u_s` through a
    /// right angle, `u_s^2 / 4a` (at most [`APPROACH_SHARE`] of the way; with `u_s^2 / a`,
    /// a blend reversing `u_s`, passing slowly never paid against stopping on the unit
    /// test's path). A run too short after all
    /// is slowed by `slow_short_runs`; the points stay on the path's straight runs.
    fn place_approaches(&mut self, j: usize) {
        for (approach, outer, outer_run, approach_run) in
            [(j - 1, j - 2, j - 2, j - 1), (j + 1, j + 2, j + 1, j)]
        {
            let corner = &self.points[j];
            let way: Vec<f64> = self.points[outer]
                .iter()
                .zip(corner)
                .map(|(o, c)| o - c)
                .collect();
            let fastest = way
                .iter()
                .zip(self.speeds)
                .map(|(x, v)| x.abs() / v)
                .fold(0.0, f64::max);
            let accel = way
                .iter()
                .zip(self.accels)
                .filter(|(x, _)| x.abs() > 0.0)
                .map(|(x, a)| a / x.abs())
                .fold(f64::INFINITY, f64::min);
            let (u, slow) = (
                1.0 / (fastest * self.slower[outer_run]),
                1.0 / (fastest * self.slower[approach_run]),
            );
            let share = ((u * u - slow * slow) / (2.0 * accel) * 1.02
                + slow * slow / (4.0 * accel))
                .min(APPROACH_SHARE);
            self.points[approach] = corner
                .iter()
                .zip(&way)
                .map(|(c, w)| c + w * share)
                .collect();
        }
    }

    /// The profile sampled every `dt` seconds, its end sampled too.
    fn sample(&self, knots: &[Knot], dt: f64) -> crate::Result<Profile> {
        let mut at = Vec::with_capacity(knots.len());
        let mut clock = knots.first().map_or(0.0, |k| k.blend / 2.0);
        for k in knots {
            at.push(clock);
            clock += k.duration;
        }
        let end = at.last().copied().unwrap_or(0.0) + knots.last().map_or(0.0, |k| k.blend / 2.0);
        let samples = (end / dt).ceil();
        if samples.is_nan() || samples > MAX_PROFILE_SAMPLES as f64 {
            return Err(crate::Error::TooLarge {
                what: "the motion profile".into(),
                estimate: format!("{samples:.3e} samples ({end:.3e} s at dt {dt} s)"),
                limit: format!("{MAX_PROFILE_SAMPLES} samples"),
                advice: "raise the acceleration and speed limits or dt".into(),
            });
        }
        let samples = (samples as usize).max(1);
        let mut times = Vec::with_capacity(samples + 1);
        let mut positions = Vec::with_capacity(samples + 1);
        let mut i = 0;
        for s in 0..=samples {
            let t = if s == samples { end } else { s as f64 * dt };
            while i + 1 < knots.len() && t > at[i + 1] - knots[i + 1].blend / 2.0 {
                i += 1;
            }
            let k = &knots[i];
            let into = t - (at[i] - k.blend / 2.0);
            let position: Vec<f64> = if into <= k.blend && k.blend > 0.0 {
                // Within the blend: from the incoming line at constant acceleration.
                (0..k.point.len())
                    .map(|a| {
                        k.point[a]
                            + k.v_in[a] * (into - k.blend / 2.0)
                            + (k.v_out[a] - k.v_in[a]) * into * into / (2.0 * k.blend)
                    })
                    .collect()
            } else {
                (0..k.point.len())
                    .map(|a| k.point[a] + k.v_out[a] * (t - at[i]))
                    .collect()
            };
            times.push(t);
            positions.push(position);
        }
        // The ends exactly, not to rounding.
        if let (Some(first), Some(last)) = (self.points.first(), self.points.last()) {
            positions[0] = first.clone();
            *positions.last_mut().expect("two samples at least") = last.clone();
        }
        Ok(Profile { times, positions })
    }
}

/// `path` with circular axes unwrapped: each move becomes the short way round (a period of
/// 360 turns 358 -> 0 into 358 -> 360), so that a profile drives the motion meant.
/// `periods[k]` is `Some(period)` for a circular axis.
pub fn unwrap(path: &[Vec<f64>], periods: &[Option<f64>]) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = Vec::with_capacity(path.len());
    for config in path {
        let mut v = config.clone();
        if let Some(prev) = out.last() {
            for ((x, p), period) in v.iter_mut().zip(prev).zip(periods) {
                if let Some(period) = period {
                    *x = p + ((*x - p + period / 2.0).rem_euclid(*period) - period / 2.0);
                }
            }
        }
        out.push(v);
    }
    out
}

/// The time along an unwrapped path with every axis at its speed at once, so that each
/// straight move takes the time of its slowest axis (no acceleration): the grid planners'
/// time cost. Cumulative, one value per configuration.
pub fn path_times(path: &[Vec<f64>], speeds: &[f64]) -> Vec<f64> {
    let mut clock = 0.0;
    let mut times = Vec::with_capacity(path.len());
    for (k, config) in path.iter().enumerate() {
        if k > 0 {
            clock += config
                .iter()
                .zip(&path[k - 1])
                .zip(speeds)
                .map(|((b, a), v)| (b - a).abs() / v)
                .fold(0.0, f64::max);
        }
        times.push(clock);
    }
    times
}

/// A path as CSV, as `cspace plan --out` writes it and `cspace verify` reads it: `time`,
/// then one column per axis, one row per configuration. Circular axes (`periods[k]` is
/// `Some`) are written unwrapped, the way the certified motion went (358 then 362, not 358
/// then 2), so that a controller given these absolute targets does not take the other,
/// unchecked way round; a comment line says so.
pub fn path_csv(
    axis_names: &[&str],
    times: &[f64],
    path: &[Vec<f64>],
    periods: &[Option<f64>],
) -> String {
    let mut out = String::new();
    if periods.iter().any(Option::is_some) {
        out += "# positions are continuous (unwrapped): each move goes the way the path was \
                checked, and circular axes may leave their grid's first turn\n";
    }
    out += &format!("time,{}\n", axis_names.join(","));
    for (t, config) in times.iter().zip(unwrap(path, periods)) {
        let values: Vec<String> = config.iter().map(|v| v.to_string()).collect();
        out += &format!("{t},{}\n", values.join(","));
    }
    out
}

/// How a grid sweep is laid out in time.
#[derive(Debug, Clone, PartialEq)]
pub enum SweepTiming {
    /// The nested loops as they are: each cell held for `dwell` seconds, the next cell at
    /// once, so an axis that starts over jumps from its last value to its first (the paper's
    /// Fig. 12 b, "smoothing off").
    Steps {
        /// Seconds per cell.
        dwell: f64,
    },
    /// Every move between consecutive cells, start-overs included, driven rest to rest within
    /// per-axis limits (synchronised trapezoids), then `dwell` seconds at the cell: no jumps
    /// (the paper's Fig. 12 a, "smoothing on").
    Smooth {
        /// Seconds at rest at each cell.
        dwell: f64,
        /// Speed limits per axis (task units per second).
        speeds: Vec<f64>,
        /// Acceleration limits per axis (task units per second squared).
        accels: Vec<f64>,
        /// Sample interval during moves (s).
        dt: f64,
    },
}

/// The grid swept as the paper's nested loops (first axis outermost, last axis fastest)
/// turned into time-domain positions. `values[k]` are axis `k`'s grid values. `row` gets
/// each sample: time, positions, and the cell's C-order index when the robot is at a cell.
/// Streams: nothing is held but the current cell.
pub fn sweep_profile<E: From<crate::Error>>(
    values: &[Vec<f64>],
    timing: &SweepTiming,
    row: &mut impl FnMut(f64, &[f64], Option<u64>) -> Result<(), E>,
) -> Result<(), E> {
    let n = values.len();
    if values.iter().any(|v| v.is_empty()) {
        return Ok(());
    }
    let mut index = vec![0usize; n];
    let mut here: Vec<f64> = values.iter().map(|v| v[0]).collect();
    let mut clock = 0.0;
    let mut cell = 0u64;
    let (SweepTiming::Steps { dwell } | SweepTiming::Smooth { dwell, .. }) = timing;
    loop {
        row(clock, &here, Some(cell))?;
        clock += dwell;
        // The next cell in C order.
        let Some(k) = (0..n).rev().find(|&k| index[k] + 1 < values[k].len()) else {
            break;
        };
        index[k] += 1;
        index[k + 1..].fill(0);
        let next: Vec<f64> = index.iter().zip(values).map(|(&i, v)| v[i]).collect();
        if let SweepTiming::Smooth {
            speeds, accels, dt, ..
        } = timing
        {
            // The end of the rest, so that an interpolating simulator holds still through it.
            if *dwell > 0.0 {
                row(clock, &here, Some(cell))?;
            }
            let moved = time_parameterize(&[here.clone(), next.clone()], speeds, accels, *dt)?;
            // The last sample is the arrival, written as the next cell's first row.
            let samples = moved.times.len().saturating_sub(1);
            for (t, p) in moved.times[..samples].iter().zip(&moved.positions).skip(1) {
                row(clock + t, p, None)?;
            }
            clock += moved.times.last().copied().unwrap_or(0.0);
        }
        here = next;
        cell += 1;
    }
    Ok(())
}

impl Profile {
    /// CSV: time, the absolute positions, then the incremental positions (the start reset
    /// to zero, as the paper drives its turrets).
    pub fn to_csv(&self, axis_names: &[&str]) -> String {
        let mut out = String::from("time");
        for n in axis_names {
            out += &format!(",{n}");
        }
        for n in axis_names {
            out += &format!(",{n}_incremental");
        }
        out.push('\n');
        let start = self.positions.first().cloned().unwrap_or_default();
        for (t, p) in self.times.iter().zip(&self.positions) {
            out += &format!("{t}");
            for v in p {
                out += &format!(",{v}");
            }
            for (v, s) in p.iter().zip(&start) {
                out += &format!(",{}", v - s);
            }
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Largest speed and acceleration per axis by finite differences.
    fn limits_seen(p: &Profile) -> (Vec<f64>, Vec<f64>) {
        let n = p.positions[0].len();
        let (mut v, mut a) = (vec![0.0f64; n], vec![0.0f64; n]);
        for k in 1..p.times.len() {
            let dt = p.times[k] - p.times[k - 1];
            for (j, vj) in v.iter_mut().enumerate() {
                *vj = vj.max(((p.positions[k][j] - p.positions[k - 1][j]) / dt).abs());
            }
        }
        for k in 1..p.times.len() - 1 {
            let (d0, d1) = (p.times[k] - p.times[k - 1], p.times[k + 1] - p.times[k]);
            for (j, aj) in a.iter_mut().enumerate() {
                let v0 = (p.positions[k][j] - p.positions[k - 1][j]) / d0;
                let v1 = (p.positions[k + 1][j] - p.positions[k][j]) / d1;
                *aj = aj.max(((v1 - v0) / ((d0 + d1) / 2.0)).abs());
            }
        }
        (v, a)
    }

    #[test]
    fn limits_hold_and_axes_arrive_together() {
        let path = vec![
            vec![0.0, 0.0],
            vec![2.0, 2.0],
            vec![4.0, 4.0],
            vec![6.0, 4.0],
            vec![6.0, 10.0],
        ];
        let (speeds, accels) = ([2.0, 1.0], [4.0, 0.5]);
        let p = time_parameterize(&path, &speeds, &accels, 0.01).unwrap();
        let (v, a) = limits_seen(&p);
        for j in 0..2 {
            assert!(v[j] <= speeds[j] * 1.0001, "axis {j}: speed {}", v[j]);
            assert!(a[j] <= accels[j] * 1.05, "axis {j}: acceleration {}", a[j]);
        }
        assert_eq!(p.positions.last().unwrap(), &vec![6.0, 10.0]);
        // The first two moves are one straight run: driven without a stop at (2, 2).
        assert_eq!(straight_runs(&path).len(), 4);
        // The diagonal run: both axes move in step, so they reach (4, 4) at the same sample.
        let k = p
            .positions
            .iter()
            .position(|q| q == &vec![4.0, 4.0])
            .unwrap();
        assert!(p.positions[..k].iter().all(|q| (q[0] - q[1]).abs() < 1e-12));
        let csv = p.to_csv(&["x", "y"]);
        assert!(
            csv.starts_with("time,x,y,x_incremental,y_incremental\n0,0,0,0,0\n"),
            "{csv}"
        );
    }

    /// The distance from `q` to the polyline `path`, per axis the largest.
    fn off_the_path(q: &[f64], path: &[Vec<f64>]) -> f64 {
        path.windows(2)
            .map(|w| {
                let d: Vec<f64> = w[0].iter().zip(&w[1]).map(|(a, b)| b - a).collect();
                let dd: f64 = d.iter().map(|x| x * x).sum();
                let t = (q
                    .iter()
                    .zip(&w[0])
                    .zip(&d)
                    .map(|((x, a), e)| (x - a) * e)
                    .sum::<f64>()
                    / dd)
                    .clamp(0.0, 1.0);
                q.iter()
                    .zip(&w[0])
                    .zip(&d)
                    .map(|((x, a), e)| (x - a - t * e).abs())
                    .fold(0.0, f64::max)
            })
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn blends_keep_the_limits_stay_in_their_boxes_and_stop_where_none_is_clear() {
        let path = vec![
            vec![0.0, 0.0],
            vec![4.0, 1.0],
            vec![5.0, 6.0],
            vec![9.0, 6.5],
            vec![2.0, 9.0],
        ];
        let (speeds, accels) = ([2.0, 1.5], [3.0, 2.0]);
        let rest = time_parameterize(&path, &speeds, &accels, 0.01).unwrap();
        let asked = std::sync::Mutex::new(Vec::new());
        let anything = |corner: &[f64], radii: &[f64]| {
            asked
                .lock()
                .unwrap()
                .push((corner.to_vec(), radii.to_vec()));
            true
        };
        let (p, report) = blended(&path, &speeds, &accels, 0.01, &anything).unwrap();
        assert_eq!((report.blended, report.stopped), (3, 0));
        assert!(
            report.seconds < report.rest_to_rest_seconds * 0.9,
            "{report:?}"
        );
        assert_eq!(report.rest_to_rest_seconds, *rest.times.last().unwrap());
        let (v, a) = limits_seen(&p);
        for j in 0..2 {
            assert!(v[j] <= speeds[j] * 1.0001, "axis {j}: speed {}", v[j]);
            assert!(a[j] <= accels[j] * 1.05, "axis {j}: acceleration {}", a[j]);
        }
        assert_eq!(p.positions.first().unwrap(), &path[0]);
        assert_eq!(p.positions.last().unwrap(), path.last().unwrap());
        // Off the path only within a box that was shown clear: the boxes are what the
        // certificate rests on.
        let boxes = asked.lock().unwrap().clone();
        for q in &p.positions {
            let inside = boxes.iter().any(|(c, r)| {
                q.iter()
                    .zip(c)
                    .zip(r)
                    .all(|((x, c), r)| (x - c).abs() <= r * (1.0 + 1e-9) + 1e-12)
            });
            assert!(off_the_path(q, &path) < 1e-9 || inside, "{q:?} strays");
        }
        // Nowhere clear: every corner a stop, and the rest-to-rest profile itself.
        let (p, report) = blended(&path, &speeds, &accels, 0.01, &|_, _| false).unwrap();
        assert_eq!((report.blended, report.stopped), (0, 3));
        assert_eq!(p, rest);
        // Clear only for small boxes: corners are approached slower, still faster than
        // stopping, and still never off the path outside a clear box.
        let small = |_: &[f64], r: &[f64]| r.iter().all(|r| *r < 0.4);
        let (p, report) = blended(&path, &speeds, &accels, 0.01, &small).unwrap();
        assert_eq!(report.blended, 3, "{report:?}");
        assert!(report.seconds < report.rest_to_rest_seconds, "{report:?}");
        for q in &p.positions {
            let near_corner = path[1..4]
                .iter()
                .any(|c| q.iter().zip(c).all(|(x, c)| (x - c).abs() < 0.4));
            assert!(off_the_path(q, &path) < 1e-9 || near_corner, "{q:?} strays");
        }
    }

    #[test]
    fn unwrapping_takes_the_short_way_and_times_follow_the_slowest_axis() {
        let path = vec![vec![356.0, 0.0], vec![2.0, 1.0], vec![358.0, 1.0]];
        let u = unwrap(&path, &[Some(360.0), None]);
        assert_eq!(
            u,
            vec![vec![356.0, 0.0], vec![362.0, 1.0], vec![358.0, 1.0]]
        );
        assert_eq!(path_times(&u, &[2.0, 0.1]), vec![0.0, 10.0, 12.0]);
    }

    #[test]
    fn a_profile_of_unbounded_length_is_refused_before_it_is_made() {
        let path = [vec![0.0, 0.0], vec![90.0, 10.0]];
        let err = time_parameterize(&path, &[30.0, 30.0], &[1e-300, 60.0], 0.05).unwrap_err();
        let text = err.to_string();
        assert!(matches!(err, crate::Error::TooLarge { .. }), "{text}");
        assert!(
            text.contains("samples") && text.contains("--max-accel"),
            "{text}"
        );
        let err = time_parameterize(&path, &[1e-300, 30.0], &[60.0, 60.0], 1e-9).unwrap_err();
        assert!(err.to_string().contains("2000000 samples"), "{err}");
        let fine = time_parameterize(&path, &[30.0, 30.0], &[60.0, 60.0], 0.05).unwrap();
        assert_eq!(fine.positions.last(), Some(&vec![90.0, 10.0]));
    }

    fn sweep(timing: &SweepTiming) -> Vec<(f64, Vec<f64>, Option<u64>)> {
        let values = vec![vec![0.0, 1.0], vec![10.0, 20.0, 30.0]];
        let mut rows = Vec::new();
        sweep_profile::<crate::Error>(&values, timing, &mut |t, p, c| {
            rows.push((t, p.to_vec(), c));
            Ok(())
        })
        .unwrap();
        rows
    }

    #[test]
    fn a_sweep_without_smoothing_jumps_and_with_smoothing_does_not() {
        let steps = sweep(&SweepTiming::Steps { dwell: 1.0 });
        assert_eq!(steps.len(), 6);
        assert_eq!(steps[2], (2.0, vec![0.0, 30.0], Some(2)));
        // The inner axis starts over at once: 30 -> 10 in one row.
        assert_eq!(steps[3], (3.0, vec![1.0, 10.0], Some(3)));
        let smooth = sweep(&SweepTiming::Smooth {
            dwell: 1.0,
            speeds: vec![1.0, 10.0],
            accels: vec![2.0, 20.0],
            dt: 0.05,
        });
        let mut cells: Vec<(u64, &Vec<f64>)> =
            smooth.iter().filter_map(|r| Some((r.2?, &r.1))).collect();
        cells.dedup();
        assert_eq!(cells.len(), 6);
        assert_eq!(cells[3], (3, &vec![1.0, 10.0]));
        // No sample moves an axis faster than its limit, start-overs included.
        for w in smooth.windows(2) {
            let dt = w[1].0 - w[0].0;
            for (k, limit) in [1.0, 10.0].iter().enumerate() {
                let v = (w[1].1[k] - w[0].1[k]).abs() / dt;
                assert!(v <= limit * 1.0001, "axis {k} at {:.2} s: {v}", w[0].0);
            }
        }
    }

    #[test]
    fn a_short_move_is_a_triangle() {
        let p = time_parameterize(&[vec![0.0], vec![0.5]], &[10.0], &[2.0], 0.001).unwrap();
        // Never at 10 units/s: accelerate for 0.5 s, brake for 0.5 s.
        assert!((p.times.last().unwrap() - 1.0).abs() < 1e-9);
        let (v, _) = limits_seen(&p);
        assert!(v[0] <= 1.0 + 1e-3);
    }
}

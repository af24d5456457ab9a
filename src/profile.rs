//! Motion profiles: a path time-parameterised with per-axis velocity and acceleration limits.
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
fn trapezoid(v: f64, a: f64) -> (f64, f64, f64) {
    let ramp = v / a;
    if a * ramp * ramp >= 1.0 {
        // Never reaches v: a triangle.
        let t = (1.0 / a).sqrt();
        (t, 0.0, a * t)
    } else {
        (ramp, (1.0 - a * ramp * ramp) / v, v)
    }
}

fn s_at(t: f64, (ramp, cruise, peak): (f64, f64, f64)) -> f64 {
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

/// Time-parameterises `path` (task units; circular axes already unwrapped, so that each move
/// is the one meant) with speed limits `speeds` and acceleration limits `accels` per axis,
/// sampled every `dt` seconds (the end of every run is sampled too).
pub fn time_parameterize(path: &[Vec<f64>], speeds: &[f64], accels: &[f64], dt: f64) -> Profile {
    let runs = straight_runs(path);
    let mut times = vec![0.0];
    let mut positions: Vec<Vec<f64>> = runs.iter().take(1).cloned().collect();
    let mut clock = 0.0;
    for w in runs.windows(2) {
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
        let samples = ((duration / dt).ceil() as usize).max(1);
        for i in 1..=samples {
            let t = duration * i as f64 / samples as f64;
            let s = if i == samples { 1.0 } else { s_at(t, shape) };
            times.push(clock + t);
            positions.push(w[0].iter().zip(&d).map(|(p, x)| p + x * s).collect());
        }
        clock += duration;
    }
    Profile { times, positions }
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
        let p = time_parameterize(&path, &speeds, &accels, 0.01);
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

    #[test]
    fn a_short_move_is_a_triangle() {
        let p = time_parameterize(&[vec![0.0], vec![0.5]], &[10.0], &[2.0], 0.001);
        // Never at 10 units/s: accelerate for 0.5 s, brake for 0.5 s.
        assert!((p.times.last().unwrap() - 1.0).abs() < 1e-9);
        let (v, _) = limits_seen(&p);
        assert!(v[0] <= 1.0 + 1e-3);
    }
}

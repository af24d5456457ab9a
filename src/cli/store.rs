//! `cspace compute TASK --out cs.zarr [--shard K/N | --finish]`: the units of a Zarr store
//! run here, skipping those already done, with a progress bar over units.

use crate::scene::Scene;
use crate::store::{Store, StoreOptions, Unit};
use crate::Method;
use anyhow::Context;
use std::path::Path;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

/// What the command line asks of the store.
pub struct Plan<'a> {
    pub shard: Option<&'a str>,
    pub finish: bool,
    pub chunks: Option<&'a str>,
    pub threads: Option<usize>,
    pub quiet: bool,
}

/// `K/N` into (K, N), K from 0 to N - 1.
fn parse_shard(text: &str) -> anyhow::Result<(usize, usize)> {
    let (k, n) = text
        .split_once('/')
        .with_context(|| format!("--shard {text}: write K/N, e.g. 0/4"))?;
    let (k, n): (usize, usize) = (
        k.trim()
            .parse()
            .with_context(|| format!("--shard {text}: `{k}` is not a shard number"))?,
        n.trim()
            .parse()
            .with_context(|| format!("--shard {text}: `{n}` is not a shard count"))?,
    );
    anyhow::ensure!(
        n >= 1 && k < n,
        "--shard {text}: K runs from 0 to N - 1 (N at least 1)"
    );
    Ok((k, n))
}

fn parse_chunks(text: &str) -> anyhow::Result<Vec<usize>> {
    text.split(',')
        .map(|v| {
            v.trim()
                .parse()
                .with_context(|| format!("--chunks: `{v}` is not a chunk length"))
        })
        .collect()
}

/// Computes the store at `out`: opens it, picks this shard's units, runs them with a
/// progress bar and finishes it when asked. Long because it is the command's script, step
/// by step as it prints them.
pub fn run(
    out: &Path,
    scene: Arc<Scene>,
    method: Method,
    options: StoreOptions,
    plan: Plan,
) -> anyhow::Result<ExitCode> {
    let shard = plan.shard.map(parse_shard).transpose()?;
    let chunks = plan.chunks.map(parse_chunks).transpose()?;
    let store =
        Store::open(out, scene.clone(), method, options, chunks).map_err(super::with_flags)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(plan.threads.unwrap_or(0))
        .build()
        .context("starting the worker threads")?;
    pool.install(|| {
        let clock = Instant::now();
        let oracle = store.oracle();
        if options.occupancy_only {
            let decided = store.pairs_in_occupancy_units().len();
            let pairs = scene.pairs().len();
            println!(
                "{}: occupancy only: {decided} of {pairs} pairs are decided in the occupancy \
                 units; {}",
                out.display(),
                if decided == pairs {
                    "no factor is stored".to_string()
                } else {
                    format!(
                        "the {} others miss an axis that the chunks {:?} cut and are \
                         computed whole, as factor units{}",
                        pairs - decided,
                        store.chunks(),
                        if decided == 0 {
                            " (chunks cutting fewer axes let pairs be decided chunk by chunk)"
                        } else {
                            ""
                        }
                    )
                }
            );
        }
        let factor_units = store.factor_units();
        let factors_left = !store.missing(&factor_units).is_empty();
        let todo: Vec<Unit> = match (shard, plan.finish) {
            // The occupancy units need every factor unit: a shard runs its slice of them once
            // the factor units are all done (its second run), so that no single process is
            // left the occupancy units, which decide pairs with the occupancy alone wanted.
            (Some((k, n)), _) => (if factors_left {
                factor_units.clone()
            } else {
                store.or_units()
            })
            .into_iter()
            .enumerate()
            .filter(|(i, _)| i % n == k)
            .map(|(_, u)| u)
            .collect(),
            (None, true) => {
                let missing = store.missing(&factor_units);
                if !missing.is_empty() {
                    let names: Vec<String> = missing.iter().take(10).map(Unit::name).collect();
                    anyhow::bail!(
                        "{}: {} of {} factor units are not done ({}{}): run the missing shards first",
                        out.display(),
                        missing.len(),
                        factor_units.len(),
                        names.join(", "),
                        if missing.len() > 10 { ", ..." } else { "" }
                    );
                }
                store.or_units()
            }
            (None, false) => store.units(),
        };
        let missing = store.missing(&todo);
        let bar = super::progress_bar(missing.len() as u64, plan.quiet, "units");
        for unit in &missing {
            store
                .run(&oracle, *unit)
                .with_context(|| format!("unit {}", unit.name()))?;
            bar.inc(1);
        }
        bar.finish_and_clear();
        let what = match shard {
            Some((k, n)) if factors_left => format!("shard {k}/{n} of the factor units"),
            Some((k, n)) => format!("shard {k}/{n} of the occupancy units"),
            None => "store".into(),
        };
        println!(
            "{}: {what}: ran {} of its {} units in {:.1} s ({} were done already)",
            out.display(),
            missing.len(),
            todo.len(),
            clock.elapsed().as_secs_f64(),
            todo.len() - missing.len()
        );
        if shard.is_some() {
            if factors_left && store.missing(&factor_units).is_empty() {
                println!(
                    "every factor unit is done: the same shards run again take the {} occupancy \
                     units, or --finish runs them here",
                    store.or_units().len()
                );
            }
            return Ok(ExitCode::SUCCESS);
        }
        let meta = store.finish()?;
        let cells = scene.cell_count();
        println!(
            "wrote {}: {} cells ({}), {} occupied ({:.2}%), chunks {:?}, {} units",
            out.display(),
            cells,
            meta.axes
                .iter()
                .map(|a| a.count.to_string())
                .collect::<Vec<_>>()
                .join(" x "),
            meta.occupied_cells,
            100.0 * meta.occupied_cells as f64 / cells as f64,
            store.chunks(),
            store.units().len()
        );
        Ok(ExitCode::SUCCESS)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_from_zero() {
        assert_eq!(parse_shard("0/3").unwrap(), (0, 3));
        assert_eq!(parse_shard("2/3").unwrap(), (2, 3));
        for bad in ["3/3", "1", "a/2", "1/0", "-1/2"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }
}

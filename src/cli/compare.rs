use crate::cspace::compare;
use crate::cspace::Regions;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// The first C-space file (.npz or Zarr store; a store is read a chunk at a time).
    first: PathBuf,
    /// The second, over the same grid.
    second: PathBuf,
    /// Exit with status 1 when more than this percentage of all cells differ.
    #[arg(long, value_name = "PERCENT")]
    max_diff: Option<f64>,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(p) = args.max_diff {
        anyhow::ensure!(
            p.is_finite() && (0.0..=100.0).contains(&p),
            "--max-diff {p}: give a percentage from 0 to 100"
        );
    }
    let (a, b) = (
        crate::store::open(&args.first)?,
        crate::store::open(&args.second)?,
    );
    let c = compare(&a, &b)?;
    let describe = |m: &crate::cspace::Meta| {
        format!(
            "{}, {} engine, d_m {} m",
            m.method, m.engine, m.point_spacing
        )
    };
    println!("first:  {} ({})", args.first.display(), describe(a.meta()));
    println!("second: {} ({})", args.second.display(), describe(b.meta()));
    println!(
        "{} of {} cells differ ({:.4}% of all cells, {:.3}% of the {} occupied in either): {} occupied in the first only, {} in the second only",
        c.differing(),
        c.cells,
        c.percent_of_cells(),
        c.percent_of_occupied(),
        c.occupied_either,
        c.only_first,
        c.only_second
    );
    let without_factors: Vec<String> = [(&args.first, a.meta()), (&args.second, b.meta())]
        .iter()
        .filter(|(_, m)| m.factors.is_empty())
        .map(|(path, _)| path.display().to_string())
        .collect();
    if c.differing() > 0 && !without_factors.is_empty() {
        println!(
            "no pair is named: {} holds no pair factors (--occupancy-only, or the reference \
             engine); `query --blocking --task TASK` names the pairs at a cell",
            without_factors.join(" and ")
        );
    }
    if !c.pairs.is_empty() {
        println!("by the pair whose factors differ there:");
        for p in &c.pairs {
            println!(
                "  {:<10} {:<10} {:>9} first only {:>9} second only",
                p.a, p.b, p.only_first, p.only_second
            );
        }
    }
    match args.max_diff {
        Some(limit) if c.percent_of_cells() > limit => {
            eprintln!(
                "error: {:.4}% of the cells differ, more than --max-diff {limit}%",
                c.percent_of_cells()
            );
            Ok(ExitCode::FAILURE)
        }
        _ => Ok(ExitCode::SUCCESS),
    }
}

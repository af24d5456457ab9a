//! The `cspace` command: a thin layer over the library (see `cspace::cli`).

fn main() -> std::process::ExitCode {
    cspace::cli::main(std::env::args().collect())
}

use crate::scene::packages::PackageIndex;
use crate::scene::xacro::expand_with_messages;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// The xacro file.
    file: PathBuf,
    /// An argument, `name=value` (repeatable).
    #[arg(long = "xacro-arg", value_name = "NAME=VALUE", value_parser = super::parse_xacro_arg)]
    xacro_args: Vec<(String, String)>,
    /// Directory searched for packages (`$(find)`, repeatable); ROS_PACKAGE_PATH after.
    #[arg(long = "package-path", value_name = "DIR")]
    package_paths: Vec<PathBuf>,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let packages = PackageIndex::new(&args.package_paths);
    let (text, messages) = expand_with_messages(&args.file, &args.xacro_args, &packages)?;
    // On stderr, as python xacro prints them: stdout is the document.
    for message in messages {
        eprintln!("warning: {message}");
    }
    print!("{text}");
    Ok(ExitCode::SUCCESS)
}

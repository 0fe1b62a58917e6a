use clap::Parser;

fn main() -> std::process::ExitCode {
    repose::cli::run(repose::cli::Cli::parse())
}

use clap::Parser;
use std::process::ExitCode;

/// Parses the command line (clap: `--help` exits 0, a usage error 2 on standard error), runs
/// it, and maps its error to the exit codes `repose --help` lists: 1 a failed run, 2 an input
/// error.
fn main() -> ExitCode {
    match repose::cli::run(repose::cli::Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            e.report();
            ExitCode::from(e.exit_code())
        }
    }
}

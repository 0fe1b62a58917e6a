//! The command line's one error type and its exit codes.
//!
//! Every command returns `Result<(), CliError>`; `main` reports the error and exits with its
//! code. The codes are few and fixed (also in `repose --help` and the guide's CLI chapter):
//!
//! | code | meaning |
//! |------|---------|
//! | 0 | success |
//! | 1 | a run failed: a simulation, a calibration job, a benchmark check, an output file that cannot be written, a service that cannot be reached or is unhealthy |
//! | 2 | usage or input error: an unknown flag or a bad value (clap's own code for these), a value out of its range, an input file that cannot be read, an invalid material or mesh |

use crate::dem::EngineError;

/// Exit code of a run that failed (not the input's fault).
pub const EXIT_FAILED: u8 = 1;
/// Exit code of a usage or input error; clap exits with it too.
pub const EXIT_INPUT: u8 = 2;

/// Whose fault an error is, which decides the exit code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// The command line or an input file: exit [`EXIT_INPUT`].
    Input,
    /// The run itself: exit [`EXIT_FAILED`].
    Failed,
}

/// Why a command failed: the flag or field at fault, if one is, and the reason.
#[derive(Debug, Clone)]
pub struct CliError {
    /// Which exit code it gives: an input error or a failed run.
    pub kind: ErrorKind,
    /// The flag (`--impacts`), argument (`FILE`) or a file's field (`m.json: grading[2].size_mm`)
    /// the error is about.
    pub field: Option<String>,
    /// Why, in words.
    pub message: String,
    /// The error as JSON for standard output, printed by the commands whose result is JSON
    /// (`None`: nothing, because the command already printed its own report).
    pub json: Option<serde_json::Value>,
}

impl CliError {
    fn new(kind: ErrorKind, field: Option<String>, message: String) -> Self {
        let mut error = Self {
            kind,
            field,
            message,
            json: None,
        };
        let mut json = serde_json::json!({ "error": error.to_string() });
        if let Some(f) = error.field.as_deref().filter(|f| f.starts_with("--")) {
            json["flag"] = f.into();
        }
        error.json = Some(json);
        error
    }

    /// A bad value of `flag` (written as on the command line, `--fill-mass-fraction`).
    pub fn flag(flag: impl Into<String>, message: impl Into<String>) -> Self {
        Self::new(ErrorKind::Input, Some(flag.into()), message.into())
    }

    /// A bad value of the engine's input `field` (`fill_mass_fraction`), named as its flag.
    pub fn field_flag(field: &str, message: impl Into<String>) -> Self {
        Self::flag(format!("--{}", field.replace('_', "-")), message)
    }

    /// An input error that no single flag owns.
    pub fn input(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::Input, None, message.into())
    }

    /// A run that failed.
    pub fn failed(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::Failed, None, message.into())
    }

    /// An engine error: a refused input exits 2, anything else (instability, time limit) 1.
    pub fn engine(e: &EngineError) -> Self {
        match e {
            EngineError::InvalidInput(_) => Self::input(e.to_string()),
            _ => Self::failed(e.to_string()),
        }
    }

    /// An output that cannot be written.
    pub fn write(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        Self::failed(format!("cannot write {}: {e}", path.display()))
    }

    /// The same error with this JSON on standard output instead of the default one.
    pub fn with_json(mut self, json: Option<serde_json::Value>) -> Self {
        self.json = json;
        self
    }

    /// The process exit code.
    pub fn exit_code(&self) -> u8 {
        match self.kind {
            ErrorKind::Input => EXIT_INPUT,
            ErrorKind::Failed => EXIT_FAILED,
        }
    }

    /// The one line for standard error: `error: <field>: <why>`.
    pub fn line(&self) -> String {
        format!("error: {self}")
    }

    /// Prints the JSON (if any) on standard output and the line on standard error.
    pub fn report(&self) {
        if let Some(json) = &self.json {
            println!("{}", serde_json::to_string_pretty(json).unwrap_or_default());
        }
        if !self.message.is_empty() {
            eprintln!("{}", self.line());
        }
    }
}

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.field {
            Some(field) => write!(f, "{field}: {}", self.message),
            None => f.write_str(&self.message),
        }
    }
}

impl std::error::Error for CliError {}

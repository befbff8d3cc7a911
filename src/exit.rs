//! Exit codes of the command line: 0 success, 1 a failure while rendering, 2 bad input
//! or usage (clap's usage errors included). Every error is printed as one line.

use std::process::ExitCode;

/// Exit code of a failure while rendering.
pub const EXIT_RENDER_FAILED: u8 = 1;
/// Exit code of bad input or usage.
pub const EXIT_BAD_INPUT: u8 = 2;

/// Marks an error that happened while rendering (exit code 1); every other error is
/// bad input (exit code 2).
#[derive(Debug, thiserror::Error)]
#[error("{0:#}")]
pub struct RenderFailure(pub anyhow::Error);

/// The exit code for an error.
#[must_use]
pub fn exit_code(e: &anyhow::Error) -> u8 {
    if e.is::<RenderFailure>() {
        EXIT_RENDER_FAILED
    } else {
        EXIT_BAD_INPUT
    }
}

/// Prints `e` as `texrast: error: …` on one line and returns its exit code.
#[must_use]
pub fn report(e: &anyhow::Error) -> ExitCode {
    let text = format!("{e:#}").replace('\n', " ");
    eprintln!("texrast: error: {text}");
    ExitCode::from(exit_code(e))
}

/// Handles a clap error: help and version go to stdout with exit code 0; a usage error
/// prints its first line (which names the argument and the problem) plus a pointer to
/// `--help`, and exits with [`EXIT_BAD_INPUT`].
#[must_use]
pub fn clap_exit(e: &clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            let _ = e.print();
            ExitCode::SUCCESS
        }
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            let _ = e.print();
            ExitCode::from(EXIT_BAD_INPUT)
        }
        _ => {
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("bad usage");
            let first = first.strip_prefix("error: ").unwrap_or(first);
            eprintln!("texrast: error: {first} (see texrast --help)");
            ExitCode::from(EXIT_BAD_INPUT)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn render_failures_exit_1_everything_else_2() {
        let e = anyhow::Error::new(RenderFailure(anyhow::anyhow!("boom")));
        assert_eq!(exit_code(&e), 1);
        assert_eq!(e.to_string(), "boom");
        assert_eq!(exit_code(&anyhow::anyhow!("bad file")), 2);
    }
}

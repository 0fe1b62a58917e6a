//! `repose completions <shell>`: a completion script that knows the subcommands and their
//! flags, for each shell clap_complete supports here; an unknown shell exits 2 naming it.

use std::process::Command;

fn completions(shell: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_repose"))
        .args(["completions", shell])
        .output()
        .expect("repose completions runs")
}

#[test]
fn each_shell_gets_a_script_with_the_subcommands_and_their_flags() {
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let o = completions(shell);
        assert!(o.status.success(), "{shell}: {o:?}");
        let script = String::from_utf8(o.stdout).expect("UTF-8");
        for word in [
            "calibrate",
            "pendulum",
            "max-spin-share",
            "fill-mass-fraction",
        ] {
            assert!(script.contains(word), "{shell}: no {word}");
        }
    }
    let o = completions("tcsh-nope");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("tcsh-nope"));
}

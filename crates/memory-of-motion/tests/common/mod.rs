//! What the command-line tests share: running the real `mom` binary.

use std::process::Command;

/// Runs `mom` with `args`: exit code (-1 when killed by a signal), standard output, standard error.
pub fn mom(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mom"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

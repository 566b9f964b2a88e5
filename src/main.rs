//! The photonscope command: parse the flags, run the command, report an error once.

fn main() -> std::process::ExitCode {
    photonscope::main()
}

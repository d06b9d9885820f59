//! The `axiscal` command: parses its arguments and runs the command ([`cli`]).

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}

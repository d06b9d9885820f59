//! The `axiscal` command: parses its arguments and runs the command ([`cli`]).

mod cli;

fn main() -> std::process::ExitCode {
    // Mesa's device-select layer would print `error: XDG_RUNTIME_DIR is invalid ...` on every
    // offscreen run although nothing is wrong (see `quiet_device_select`). Skipping it takes an
    // environment variable read when the Vulkan instance is created, so it is set here, the
    // only place where that is sound: the first thing the program does.
    #[cfg(feature = "render")]
    if let Some((name, value)) = axiscal::render::quiet_device_select(|n| std::env::var_os(n)) {
        // SAFETY: no other thread exists yet (clap, rayon, ctrlc, wgpu and winit all start
        // theirs later, from `cli::main`), so nothing can read the environment while it is
        // written.
        unsafe { std::env::set_var(name, value) };
    }
    // SIGPIPE stays ignored, as Rust starts programs: a closed pipe cuts what a command
    // prints, never the files it writes (`cli::console`).
    cli::main()
}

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
    // `axiscal import ... | head`: when the reader of stdout goes away, stop as other
    // command-line tools do, quietly, instead of panicking in `println!` on the broken pipe
    // (Rust starts programs with SIGPIPE ignored).
    #[cfg(unix)]
    // SAFETY: restoring a signal's default disposition, before any other thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    cli::main()
}

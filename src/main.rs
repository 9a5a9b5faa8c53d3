//! The `camsim` command line: parses arguments (clap) and runs the library ([`camsim`]).
//! Built with the default `cli` feature.

mod cli;

/// mimalloc rather than the system allocator: glibc gives the megabyte-sized image buffers
/// back to the kernel on free and faults them in again on the next allocation. On the
/// 640 x 480 vision benchmark that was 264 000 page faults and 1.6 s of system time in 2.1 s
/// (`perf stat`, `bench/vision_speed.rs`), making a Gaussian blur 4x slower on 2 threads than
/// on 1.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    std::process::exit(cli::main());
}

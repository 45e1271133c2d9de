//! `bench`: the benchmark harness's command line (the harness is the `vkshade_bench` library).

fn main() -> std::process::ExitCode {
    vkshade_bench::main()
}

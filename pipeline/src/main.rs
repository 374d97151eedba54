//! The `lodbake` binary: everything is in the library ([`lodbake::run_cli`]).

fn main() {
    std::process::exit(lodbake::run_cli());
}

//! The `lfdnav` command (placeholder until its issue fills it).

fn main() {
    eprintln!("lfdnav: the command line is not built yet");
    std::process::exit(2);
}

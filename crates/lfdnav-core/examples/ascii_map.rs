//! Prints a generated map as text: `cargo run --example ascii_map -- hard 3`.
use lfdnav_core::generate::{generate, Category, GeneratorConfig};
use lfdnav_core::Cell;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let cat = Category::from_name(args.get(1).map_or("hard", |s| s.as_str())).expect("category");
    let seed: u64 = args.get(2).map_or(Ok(0), |s| s.parse()).expect("seed");
    let ends = [Cell::new(2, 2), Cell::new(48, 48), Cell::new(49, 2), Cell::new(3, 50)];
    let g = generate(cat, &GeneratorConfig::default(), &ends, seed).expect("generate");
    for y in 0..g.height() as i32 {
        let row: String =
            (0..g.width() as i32).map(|x| if g.is_blocked(Cell::new(x, y)) { '#' } else { '.' }).collect();
        println!("{row}");
    }
    println!("density {:.3}", g.blocked_count() as f64 / g.cells().len() as f64);
}

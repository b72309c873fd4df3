//! Reads a wide landmark table through its map's `[input]` table, as `jawlink` does, and
//! prints each specimen's landmark count and first landmark (in mm, y up):
//!
//! ```sh
//! cargo run --release -p jawlink-formats --example wide_table -- \
//!     fixtures/csv/stickleback-lateral-25.csv fixtures/maps/stickleback-lateral-25.toml
//! ```
//!
//! With a third argument `count` it prints only the number of specimens and the time taken
//! (the reader's own speed, without any mechanism).

use std::sync::Arc;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(table), Some(map)) = (args.first(), args.get(1)) else {
        eprintln!("usage: wide_table TABLE.csv MAP.toml [count]");
        std::process::exit(2);
    };
    let map = formats::read_map_file(map)?;
    let opts = formats::ReadOptions {
        mechanism: map
            .map
            .as_ref()
            .and_then(|m| m.mechanisms.first())
            .map(|m| m.mechanism.value.clone()),
        input: map.input.map(Arc::new),
        ..Default::default()
    };
    let start = std::time::Instant::now();
    let input = formats::open(table, &opts)?;
    println!(
        "{table}: units {}, grouping columns {:?}",
        input.header.units.as_deref().unwrap_or("not given"),
        input.header.group_columns
    );
    let count_only = args.get(2).is_some_and(|a| a == "count");
    let mut n = 0usize;
    for specimen in input.specimens {
        n += 1;
        match specimen {
            Ok(s) if !count_only => {
                let first = s
                    .landmarks
                    .first()
                    .and_then(|l| l.at.map(|at| (&l.key.value, at)));
                println!(
                    "{} {:?}: {} landmarks, first {first:?}",
                    s.id,
                    s.groups,
                    s.landmarks.len()
                );
            }
            Ok(_) => {}
            Err(e) => eprintln!("{e}"),
        }
    }
    if count_only {
        println!("{n} specimens in {:.3} s", start.elapsed().as_secs_f64());
    }
    Ok(())
}

//! A specimen set's own `[input]` table (issue 21, capability 2): coordinates written in the
//! set as image pixels, y down, converted before anything is computed.

use std::collections::BTreeMap;

use super::csv_rows as table;
use super::{jawlink, output, root};

/// `run -f csv` of `args`, which must succeed.
fn summary(args: &[&str]) -> Vec<BTreeMap<String, String>> {
    let (code, out, err) = output(jawlink().arg("run").args(args).args(["-f", "csv"]));
    assert_eq!(code, Some(0), "{err}");
    table(&out)
}

/// Every cell of the columns both tables have, numbers within a relative 1e-9, other cells
/// equal; `set` (the file) and `image` aside. Returns how many numbers were compared.
fn assert_same(a: &[BTreeMap<String, String>], b: &[BTreeMap<String, String>]) -> usize {
    assert_eq!(a.len(), b.len());
    let mut numbers = 0;
    for (ra, rb) in a.iter().zip(b) {
        assert_eq!(ra["status"], "ok", "{ra:?}");
        for (key, x) in ra {
            let Some(y) = rb.get(key) else { continue };
            if key == "set" || key == "image" {
                continue;
            }
            match (x.parse::<f64>(), y.parse::<f64>()) {
                (Ok(x), Ok(y)) => {
                    numbers += 1;
                    assert!(
                        (x - y).abs() <= 1e-9 * x.abs().max(1.0),
                        "{} {key}: {x} vs {y}",
                        ra["specimen"]
                    );
                }
                _ => assert_eq!(x, y, "{} {key}", ra["specimen"]),
            }
        }
    }
    numbers
}

/// `text` with every landmark line `KEY = [x, y]` rewritten by `f`.
fn rewrite_landmarks(text: &str, f: impl Fn(f64, f64) -> (f64, f64)) -> String {
    let pair = regex::Regex::new(r"(?m)^(\S+) = \[([-0-9.eE]+), ([-0-9.eE]+)\]$").unwrap();
    pair.replace_all(text, |c: &regex::Captures<'_>| {
        let (x, y) = f(c[2].parse().unwrap(), c[3].parse().unwrap());
        format!("{} = [{x:?}, {y:?}]", &c[1])
    })
    .into_owned()
}

#[test]
fn a_y_down_scaled_set_gives_the_numbers_of_the_same_set_in_cm() {
    let dir = tempfile::tempdir().unwrap();
    let original = "fixtures/specimens/grubich-westneat-2006.toml";
    let text = std::fs::read_to_string(root().join(original)).unwrap();
    // The same radiographs as image pixels: 37.8 pixels per cm, rows from the top of an
    // 800-pixel photo.
    let ppu = 37.8;
    let pixels = rewrite_landmarks(&text, |x, y| (x * ppu, 800.0 - y * ppu))
        .replace("units = \"cm\"\n", "")
        .replace(
            "\n[parameters]",
            "\n[input]\nscale = 37.8\nscale_is = \"pixels_per_unit\"\nunits = \"cm\"\ny = \"down\"\n\n[parameters]",
        );
    assert!(
        pixels.contains("[input]") && !pixels.contains("4.35, 6.09"),
        "{pixels}"
    );
    let path = dir.path().join("pixels.toml");
    std::fs::write(&path, &pixels).unwrap();
    let a = summary(&[original]);
    let b = summary(&[path.to_str().unwrap()]);
    assert!(assert_same(&a, &b) > 6 * 30);
    assert!(b.iter().all(|r| r["units"] == "cm"));
    // Read as y up, the same pixels are the mirror image: its KTs still agree, but not
    // every number does (the bite vector's angle, say).
    let up = pixels.replace("y = \"down\"", "y = \"up\"");
    std::fs::write(&path, &up).unwrap();
    let c = summary(&[path.to_str().unwrap()]);
    assert!(
        a.iter()
            .zip(&c)
            .any(|(a, c)| a["bite_vector_angle_deg"] != c["bite_vector_angle_deg"])
    );
}

#[test]
fn a_mapped_set_with_input_matches_the_tpsdig_file_and_its_map() {
    let dir = tempfile::tempdir().unwrap();
    let tps = std::fs::read_to_string(root().join("fixtures/tps/labrid-head-18.tps")).unwrap();
    let map = std::fs::read_to_string(root().join("fixtures/maps/labrid-head-18.toml")).unwrap();
    // A set with the map's tables and the file's records as image pixels (y down), scaled
    // by tpsDig's SCALE= (0.01 cm per pixel).
    let mut set = String::from(
        "[input]\nscale = 0.01\nscale_is = \"units_per_pixel\"\nunits = \"cm\"\ny = \"down\"\n\n",
    );
    set.push_str(
        &map.lines()
            .filter(|l| !l.starts_with("name"))
            .collect::<Vec<_>>()
            .join("\n"),
    );
    // Each record: `LM=` and its points, then `IMAGE=`, `ID=`, `SCALE=`.
    let mut points: Vec<(f64, f64)> = Vec::new();
    let mut records = 0;
    for line in tps.lines() {
        if let Some(id) = line.strip_prefix("ID=") {
            set.push_str(&format!(
                "\n[[specimens]]\nid = \"{id}\"\n[specimens.landmarks]\n"
            ));
            for (n, (x, y)) in points.drain(..).enumerate() {
                set.push_str(&format!("{} = [{x:?}, {:?}]\n", n + 1, 1000.0 - y));
            }
            records += 1;
        } else if let Some((x, y)) = line.split_once(' ') {
            if let (Ok(x), Ok(y)) = (x.parse::<f64>(), y.parse::<f64>()) {
                points.push((x, y));
            }
        }
    }
    assert!(records > 1);
    let path = dir.path().join("labrid.toml");
    std::fs::write(&path, &set).unwrap();
    let a = summary(&[
        "fixtures/tps/labrid-head-18.tps",
        "--map",
        "fixtures/maps/labrid-head-18.toml",
        "--units",
        "cm",
    ]);
    let b = summary(&[path.to_str().unwrap()]);
    assert!(assert_same(&a, &b) > 20, "{set}");
}

#[test]
fn a_set_s_input_naming_a_column_says_columns_are_for_csv_files() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.toml");
    std::fs::write(
        &path,
        "mechanism = \"oral\"\n[input]\nspecimen = \"FishEc\"\n[[specimens]]\nid = \"a\"\n",
    )
    .unwrap();
    let (code, _, err) = output(jawlink().arg("run").arg(&path));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("it applies to CSV files"), "{err}");
    std::fs::write(
        &path,
        "mechanism = \"oral\"\nunits = \"cm\"\n[input]\nunits = \"mm\"\n[[specimens]]\nid = \"a\"\n",
    )
    .unwrap();
    let (code, _, err) = output(jawlink().arg("run").arg(&path));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("but the set says `units = \"cm\"`"), "{err}");
}

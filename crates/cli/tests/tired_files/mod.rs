//! What a tired student's files look like (issue 21, capability 7): spreadsheet rows of empty
//! cells, CRLF and CR line endings, blank lines, a last line without its end, and a
//! semicolon-separated table. Every error names the line a user opens.

use super::jawlink;

/// stderr of `jawlink run FILE -m pharyngeal` on `text`, and its exit code.
fn run(text: &str) -> (Option<i32>, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.csv");
    std::fs::write(&path, text).unwrap();
    let (code, _, stderr) =
        super::output(
            jawlink()
                .arg("run")
                .arg(&path)
                .args(["-m", "pharyngeal", "-f", "csv"]),
        );
    (code, stderr)
}

/// The line an error names (`t.csv:<line>:`).
fn error_line(stderr: &str) -> usize {
    let at = stderr.find("t.csv:").unwrap_or_else(|| panic!("{stderr}")) + "t.csv:".len();
    stderr[at..].split(':').next().unwrap().parse().unwrap()
}

/// A long landmark table whose landmark 2 is `bad`, on line 5 of the file as written with
/// `ending`: a comment, the header, landmark 1, a blank line, then landmark 2.
fn bad_on_line_5(ending: &str, last_ending: bool) -> String {
    let lines = [
        "# digitized by A.",
        "specimen,landmark,x,y",
        "1,1,4.35,6.09",
        "",
        "1,2,bad,3.51",
    ];
    let mut text = lines.join(ending);
    if last_ending {
        text.push_str(ending);
    }
    text
}

#[test]
fn error_lines_are_the_files_lines_for_every_ending() {
    for ending in ["\n", "\r\n", "\r"] {
        for last in [true, false] {
            let (code, err) = run(&bad_on_line_5(ending, last));
            assert_eq!(code, Some(1), "{ending:?}");
            assert_eq!(error_line(&err), 5, "{ending:?} {last}: {err}");
        }
    }
}

/// A spreadsheet's row of empty cells is skipped like a blank line: it fails no specimen
/// (today's "empty `specimen` cell" on the row before it) and adds no row.
#[test]
fn a_row_of_empty_cells_is_a_blank_line() {
    let base = std::fs::read_to_string(
        super::root().join("fixtures/reference/grubich-westneat-2006-landmarks.csv"),
    )
    .unwrap();
    let base = base.replacen("fish,", "specimen,", 1);
    let mut lines: Vec<&str> = base.lines().collect();
    lines.insert(3, ",,,");
    lines.push(" , , ,");
    let (code, err) = run(&(lines.join("\r\n") + "\r\n"));
    assert_eq!(code, Some(0), "{err}");
}

#[test]
fn a_semicolon_table_says_so() {
    let (code, err) = run("specimen;landmark;x;y\n1;1;4,35;6,09\n");
    assert_eq!(code, Some(2));
    assert!(err.contains("separated by `;`"), "{err}");
    assert_eq!(error_line(&err), 1);
}

/// A landmark at exactly (-1, -1), tpsDig's missing marker carried into a CSV, is read as a
/// coordinate with a warning naming the specimen and the landmark.
#[test]
fn the_missing_marker_in_a_csv_is_named() {
    let base = std::fs::read_to_string(
        super::root().join("fixtures/reference/grubich-westneat-2006-landmarks.csv"),
    )
    .unwrap()
    .replacen("fish,", "specimen,", 1);
    let text: Vec<String> = base
        .lines()
        .map(|l| match l.starts_with("3,5,") {
            true => "3,5,-1,-1".to_owned(),
            false => l.to_owned(),
        })
        .collect();
    let (_, err) = run(&(text.join("\n") + "\n"));
    assert!(
        err.contains("specimen `3`: landmark `eb4_fulcrum` is at exactly (-1, -1)"),
        "{err}"
    );
    assert_eq!(err.matches("(-1, -1)").count(), 1, "{err}");
}

//! How tpsDig records of video frames are named into strikes and frames when no
//! `--strike-pattern` says otherwise.
//!
//! Labs name frame grabs `<strike>_<frame>`: `bass03_strike2_0041`, or as a published strike
//! file does (181 strikes × 10 records), `<strike>_1` … `<strike>_9`, `<strike>_99`, with the
//! odd typo (`…_23_12tif`). The rule:
//!
//! - **strike**: the name up to its last `_` ([`split_name`]; a name without `_` is cut at its
//!   last `-`, space or `.`, else before its trailing digits). Records of one strike are
//!   consecutive and share this name;
//! - **frame**: the record's place in the strike ([`number_frames`]), counted from the number
//!   (digits, after letters if any: `frame0041`) the strike's names give their first record (so `_0000` … `_0010` stay frames 0 to 10 and
//!   `_1` … `_9`, `_99` become 1 to 10). A name whose number is out of step with its place
//!   (`_99` as the tenth record), or that gives no number (`12tif`), is a warning naming it,
//!   never a new strike.

/// The strike and frame parts of a record's name: the part before the last `_` and the
/// part after it (see the module documentation for names without `_`). The strike part may
/// be empty (`_0041`, `0041`): the file's name then stands for it.
///
/// ```
/// use formats::frames::naming::split_name;
/// assert_eq!(split_name("Lp_03_23_12tif"), ("Lp_03_23", Some("12tif")));
/// assert_eq!(split_name("bass03-strike2-0041"), ("bass03-strike2", Some("0041")));
/// assert_eq!(split_name("img0041"), ("img", Some("0041")));
/// assert_eq!(split_name("lateral"), ("lateral", None));
/// ```
pub fn split_name(name: &str) -> (&str, Option<&str>) {
    let at = name
        .rfind('_')
        .or_else(|| name.rfind(['-', ' ', '.']))
        .map(|i| (&name[..i], &name[i + 1..]));
    if let Some((strike, frame)) = at {
        return (strike, Some(frame));
    }
    let digits = name.len() - name.bytes().rev().take_while(u8::is_ascii_digit).count();
    if digits == name.len() {
        (name, None)
    } else {
        (&name[..digits], Some(&name[digits..]))
    }
}

/// The frame number a name's frame part gives: its digits, after letters if any (`0041`
/// and `frame0041` are 41; `12tif` is none), below 2^40 (a longer run of digits is no frame
/// number, and counting on from it cannot overflow).
pub fn frame_number(part: &str) -> Option<i64> {
    let digits = part.trim_start_matches(|c: char| c.is_ascii_alphabetic());
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok().filter(|n| *n < 1 << 40)
}

/// Frame numbers for the records of one strike by their order, from the frame parts of
/// their names (`None`: the name has none), and a description of every name out of step
/// (`None` when all are in step).
///
/// The first record whose part is a number sets the count: record `i` (0-based) is frame
/// `n - k + i` when record `k` is named `n` (1 + `i` when no name gives a number).
///
/// ```
/// use formats::frames::naming::number_frames;
/// let names: Vec<Option<&str>> = ["1", "2", "99"].map(Some).to_vec();
/// let (frames, warning) = number_frames(&names);
/// assert_eq!(frames, [1, 2, 3]);
/// assert!(warning.unwrap().contains("`99` (frame 3)"));
/// ```
pub fn number_frames(parts: &[Option<&str>]) -> (Vec<i64>, Option<String>) {
    let start = parts
        .iter()
        .enumerate()
        .find_map(|(k, p)| p.and_then(frame_number).map(|n| n - k as i64))
        .unwrap_or(1);
    let frames: Vec<i64> = (0..parts.len() as i64).map(|i| start + i).collect();
    let odd: Vec<String> = parts
        .iter()
        .zip(&frames)
        .filter(|(p, f)| p.and_then(frame_number) != Some(**f))
        .map(|(p, f)| match p {
            Some(p) => format!("`{p}` (frame {f})"),
            None => format!("no frame part (frame {f})"),
        })
        .collect();
    let warning = (!odd.is_empty()).then(|| {
        format!(
            "frame names out of step with the record order: {}; frames are numbered by record order (give `--strike-pattern` with a `frame` group to number them by name)",
            odd.join(", ")
        )
    });
    (frames, warning)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_published_layout_and_the_old_names_split_alike() {
        assert_eq!(split_name("fish1_s1_0000"), ("fish1_s1", Some("0000")));
        assert_eq!(split_name("Sp_a_23_99"), ("Sp_a_23", Some("99")));
        assert_eq!(split_name("_0041"), ("", Some("0041")));
        assert_eq!(split_name("0041"), ("", Some("0041")));
        assert_eq!(split_name("a b.7"), ("a b", Some("7")));
        assert_eq!(frame_number("0041"), Some(41));
        assert_eq!(frame_number("12tif"), None);
        assert_eq!(frame_number("frame0041"), Some(41));
        assert_eq!(frame_number("frame"), None);
        assert_eq!(frame_number(""), None);
        assert_eq!(frame_number("-3"), None);
        assert_eq!(frame_number("9223372036854775807"), None);
    }

    #[test]
    fn frames_follow_record_order_from_the_first_number() {
        let zero: Vec<Option<&str>> = ["0000", "0001", "0002"].map(Some).to_vec();
        assert_eq!(number_frames(&zero), (vec![0, 1, 2], None));
        // The published strike: `_1` ... `_9`, `_99`.
        let mut published: Vec<String> = (1..=9).map(|i| i.to_string()).collect();
        published.push("99".into());
        let parts: Vec<Option<&str>> = published.iter().map(|s| Some(s.as_str())).collect();
        let (frames, warning) = number_frames(&parts);
        assert_eq!(frames, (1..=10).collect::<Vec<_>>());
        let w = warning.unwrap();
        assert!(w.contains("`99` (frame 10)"), "{w}");
        assert!(!w.contains("`9` "), "{w}");
        // A typo first: the count comes from the next named record.
        let (frames, warning) = number_frames(&[Some("12tif"), Some("2"), Some("3")]);
        assert_eq!(frames, [1, 2, 3]);
        assert!(warning.unwrap().contains("`12tif` (frame 1)"));
        let (frames, warning) = number_frames(&[None, None]);
        assert_eq!(frames, [1, 2]);
        assert!(warning.unwrap().contains("no frame part (frame 2)"));
    }
}

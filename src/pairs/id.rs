//! Pair ids: the common prefix of the two record ids, cut back to whole tokens.

/// Letters with letters, digits with digits: the characters of one token.
fn same_token_kind(x: char, y: char) -> bool {
    (x.is_alphabetic() && y.is_alphabetic()) || (x.is_ascii_digit() && y.is_ascii_digit())
}

/// The stem of a pair's id: the common prefix of the two record ids, cut back to a whole
/// token, without trailing separators; empty when nothing is left (the caller then names
/// the pair `pair_<n>`).
///
/// A token is a run of letters or a run of digits: the prefix never ends inside one that
/// goes on in either id, so never inside a number (`RSN753_LOMAP_CLS000` and `..._CLS090`
/// give `RSN753_LOMAP_CLS`, not `..._CLS0`; `RSN12_x` and `RSN123_y` give `RSN`, not
/// `RSN12`). A letter run followed by a number is two tokens: `A-CAT090` and `A-CAT180`
/// give `A-CAT`. Separators are anything else (`_`, `-`, `.`, ...).
pub fn pair_id_stem(a: &str, b: &str) -> String {
    let ac: Vec<char> = a.chars().collect();
    let bc: Vec<char> = b.chars().collect();
    let mut p = ac.iter().zip(&bc).take_while(|(x, y)| x == y).count();
    if p > 0 {
        let last = ac[p - 1];
        let goes_on = |s: &[char]| s.get(p).is_some_and(|&c| same_token_kind(last, c));
        if goes_on(&ac) || goes_on(&bc) {
            while p > 0 && same_token_kind(last, ac[p - 1]) {
                p -= 1;
            }
        }
    }
    let stem: String = ac[..p].iter().collect();
    stem.trim_end_matches(|c: char| !c.is_alphanumeric())
        .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn issue_examples() {
        for (a, b, want) in [
            (
                "RSN6_IMPVALL.I_I-ELC180-hor1",
                "RSN6_IMPVALL.I_I-ELC270-hor2",
                "RSN6_IMPVALL.I_I-ELC",
            ),
            (
                "RSN753_LOMAP_CLS000-hor1",
                "RSN753_LOMAP_CLS090-hor2",
                "RSN753_LOMAP_CLS",
            ),
            (
                "RSN8883_14383980_13849360",
                "RSN8883_14383980_13849090",
                "RSN8883_14383980",
            ),
            ("CE58667_1", "CE58667_3", "CE58667"),
            ("A-CAT090", "A-CAT180", "A-CAT"),
            (
                "RSN1690_NORTH151_SYL360-hor2",
                "RSN1690_NORTH151_SYL090-hor1",
                "RSN1690_NORTH151_SYL",
            ),
            (
                "AOM0031801241951.NS",
                "AOM0031801241951.EW",
                "AOM0031801241951",
            ),
            (
                "AICH040010061330.NS2",
                "AICH040010061330.EW2",
                "AICH040010061330",
            ),
        ] {
            assert_eq!(pair_id_stem(a, b), want, "{a} + {b}");
            assert_eq!(pair_id_stem(b, a), want, "{b} + {a}");
        }
    }

    #[test]
    fn never_inside_a_token() {
        // Inside a number that goes on in one id only.
        assert_eq!(pair_id_stem("RSN12_x", "RSN123_y"), "RSN");
        assert_eq!(pair_id_stem("X1", "X12"), "X");
        // Inside a word.
        assert_eq!(pair_id_stem("site_north", "site_nadir"), "site");
        // A whole id that is a prefix of the other at a token boundary.
        assert_eq!(pair_id_stem("X", "X_2"), "X");
        // Nothing in common, or only a cut token or separators.
        assert_eq!(pair_id_stem("abc", "xyz"), "");
        assert_eq!(pair_id_stem("north", "nadir"), "");
        assert_eq!(pair_id_stem("12_a", "13_b"), "");
        assert_eq!(pair_id_stem("__a", "__b"), "");
    }
}

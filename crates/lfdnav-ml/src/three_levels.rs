//! The exit of a complete three-level subtree from its 7 split decisions, by table lookup.
//!
//! The splits are in heap order, as both the forest's blocks (`tree::blocked`,
//! `tree::ranked_blocks`) and boosting's masked trees (`boost::masked`) keep them: split `s`
//! (from 0) has children `2s + 1` and `2s + 2`, and its exits 0..8 are left to right. With bit
//! `s` of `decisions` set when split `s` sends the row right, [`EXIT`]`[decisions]` is the exit
//! the row leaves by: the three dependent steps of a walk become one load, once the 7
//! decisions are computed together (by SIMD compares).

/// `EXIT[d]`: the exit (0..8) of a three-level subtree whose splits decide `d` (bit `s` set:
/// split `s` goes right).
pub(crate) const EXIT: [u8; 128] = {
    let mut table = [0u8; 128];
    let mut decisions = 0;
    while decisions < 128 {
        let mut s = 0;
        let mut level = 0;
        while level < 3 {
            s = 2 * s + 1 + ((decisions >> s) & 1);
            level += 1;
        }
        table[decisions] = (s - 7) as u8;
        decisions += 1;
    }
    table
};

/// The exit of a three-level subtree whose splits decide the low 7 bits of `decisions`.
#[inline(always)]
pub(crate) fn exit_of(decisions: u64) -> usize {
    usize::from(EXIT[(decisions & 127) as usize])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_equals_a_walk() {
        for d in 0u64..256 {
            let mut s = 0usize;
            for _ in 0..3 {
                s = 2 * s + if d >> s & 1 == 1 { 2 } else { 1 };
            }
            assert_eq!(exit_of(d), s - 7, "decisions {d:#b}");
        }
        // All left, all right; only the root right then left twice (exit 4).
        assert_eq!((exit_of(0), exit_of(127), exit_of(1)), (0, 7, 4));
    }
}

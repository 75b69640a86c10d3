//! Points of `sobol_burley`'s Owen-scrambled, shuffled Sobol sequences in their first four
//! dimensions, bit for bit what `sobol_burley::sample_4d(index, 0, seed)` returns, computed
//! faster: the crate XORs one direction vector per set bit of the shuffled index (a loop of up
//! to 16 dependent steps, since the shuffle makes the index random), where this XORs two entries
//! of tables that hold, for each value of the index's two bytes, what their bits select (the
//! sequence is linear over GF(2) in the index's bits).

use sobol_burley::parts::{hash, hash_int4, owen_scramble_int4_rev, owen_scramble_rev, sobol_int4_rev, Int4};
use std::sync::LazyLock;

/// The length of the sequences (`sobol_burley`'s): indices are below it.
pub const SEQUENCE_LENGTH: u32 = 1 << 16;

/// The four dimensions' direction vectors XORed for each value of the bit-reversed index's top
/// byte (`high`) and next byte (`low`), the 16 bits the sequences use.
struct ByteTables {
    high: [Int4; 256],
    low: [Int4; 256],
}

static TABLES: LazyLock<ByteTables> = LazyLock::new(|| {
    let byte = |shift: u32| std::array::from_fn(|v| sobol_int4_rev((v as u32) << shift, 0));
    ByteTables {
        high: byte(24),
        low: byte(16),
    }
});

/// Point `index` (below [`SEQUENCE_LENGTH`]) of the sequence of `seed`, in its first four
/// dimensions, each in [0, 1): `sobol_burley::sample_4d(index, 0, seed)`.
#[inline]
pub fn sample_4d(index: u32, seed: u32) -> [f32; 4] {
    debug_assert!(index < SEQUENCE_LENGTH);
    // The crate's shuffle of the index, and its scramble of the four dimensions for `seed`.
    let shuffled = owen_scramble_rev(index.reverse_bits(), hash(seed ^ 0x79c6_8e4a));
    let tables = &*TABLES;
    let sobol = tables.high[(shuffled >> 24) as usize] ^ tables.low[((shuffled >> 16) & 0xff) as usize];
    let scramble = Int4::from([seed.wrapping_mul(0x9c8f_2d3b); 4])
        ^ Int4::from([0x912f_69ba, 0x174f_18ab, 0x691e_72ca, 0xb40c_c1b8]);
    owen_scramble_int4_rev(sobol, hash_int4(scramble))
        .reverse_bits()
        .to_f32_norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_point_is_the_crates() {
        // Every index of a few seeds, bit for bit (the seeds include 0 and all ones).
        for seed in [0, 1, 7, 0x51d3_0b7e, 0xdead_beef, u32::MAX] {
            for index in 0..SEQUENCE_LENGTH {
                let ours = sample_4d(index, seed).map(f32::to_bits);
                let crates = sobol_burley::sample_4d(index, 0, seed).map(f32::to_bits);
                assert_eq!(ours, crates, "index {index}, seed {seed:#x}");
            }
        }
    }

    #[test]
    fn the_tables_are_linear_in_the_index_bits() {
        // A byte's entry is the XOR of its single bits' entries (what the crate's loop sums).
        let t = &*TABLES;
        for v in 0..256usize {
            let bits = (0..8).filter(|b| v >> b & 1 == 1);
            let xor = bits.fold(Int4::from([0; 4]), |acc, b| acc ^ t.low[1 << b]);
            assert_eq!(<[u32; 4]>::from(xor), <[u32; 4]>::from(t.low[v]), "{v}");
        }
    }
}

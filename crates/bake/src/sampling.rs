//! Where inside a texel its samples lie: stratified jitter from a counter-based hash, so that a sample's
//! position depends only on (seed, texel, sample) and never on which thread draws it.

use glam::Vec2;

/// Sample positions inside a texel, as offsets in [0, 1)^2 from its top-left corner.
pub(crate) struct TexelSampler {
    samples: u32,
    /// Side of the k x k grid when `samples` is a perfect square, 0 otherwise (n-rooks).
    grid: u32,
    seed: u64,
}

impl TexelSampler {
    pub(crate) fn new(samples: u32, seed: u64) -> TexelSampler {
        let k = (samples as f64).sqrt().round() as u32;
        TexelSampler { samples, grid: if k * k == samples { k } else { 0 }, seed }
    }

    /// Offset of sample `s` of texel `texel` (its index in the image). One sample is the texel centre,
    /// the convention that makes a 1-sample bake comparable texel by texel with an analytic reference.
    pub(crate) fn offset(&self, texel: u64, s: u32) -> Vec2 {
        if self.samples == 1 {
            return Vec2::splat(0.5);
        }
        let bits = mix(self.seed ^ mix(texel.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ s as u64));
        let jitter = Vec2::new(unit(bits), unit(bits >> 32));
        let (cell, cells) = if self.grid > 0 {
            (Vec2::new((s % self.grid) as f32, (s / self.grid) as f32), self.grid as f32)
        } else {
            // n-rooks: one sample per column and per row, rows shuffled per texel.
            (Vec2::new(s as f32, self.rook_row(texel, s) as f32), self.samples as f32)
        };
        ((cell + jitter) / cells).min(Vec2::splat(1.0 - f32::EPSILON))
    }

    /// Row of sample `s` in a per-texel permutation of 0..samples (Fisher-Yates on a hashed stream).
    fn rook_row(&self, texel: u64, s: u32) -> u32 {
        let n = self.samples as usize;
        let mut rows: Vec<u32> = (0..self.samples).collect();
        let mut state = mix(self.seed ^ texel.wrapping_add(0xD1B5_4A32_D192_ED03));
        for i in (1..n).rev() {
            state = mix(state);
            rows.swap(i, (state % (i as u64 + 1)) as usize);
        }
        rows[s as usize]
    }
}

/// splitmix64's finaliser: a bijective 64-bit mixer with full avalanche.
pub(crate) fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The low 24 bits as a float in [0, 1).
pub(crate) fn unit(bits: u64) -> f32 {
    (bits & 0xFF_FFFF) as f32 / (1u32 << 24) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_sample_is_the_texel_centre() {
        assert_eq!(TexelSampler::new(1, 7).offset(123, 0), Vec2::splat(0.5));
    }

    #[test]
    fn square_counts_put_one_sample_in_each_grid_cell() {
        let sampler = TexelSampler::new(9, 7);
        for texel in [0u64, 1, 99_999] {
            let mut cells = [false; 9];
            for s in 0..9 {
                let p = sampler.offset(texel, s);
                assert!(p.cmpge(Vec2::ZERO).all() && p.cmplt(Vec2::ONE).all());
                cells[(p.x * 3.0) as usize + 3 * (p.y * 3.0) as usize] = true;
            }
            assert!(cells.iter().all(|&c| c), "texel {texel}: {cells:?}");
        }
    }

    #[test]
    fn other_counts_are_n_rooks() {
        let sampler = TexelSampler::new(5, 7);
        let mut columns = [0; 5];
        let mut rows = [0; 5];
        for s in 0..5 {
            let p = sampler.offset(42, s);
            columns[(p.x * 5.0) as usize] += 1;
            rows[(p.y * 5.0) as usize] += 1;
        }
        assert_eq!((columns, rows), ([1; 5], [1; 5]));
    }

    #[test]
    fn jitter_depends_on_seed_and_texel_only() {
        let a = TexelSampler::new(4, 1);
        assert_eq!(a.offset(10, 2), TexelSampler::new(4, 1).offset(10, 2));
        assert_ne!(a.offset(10, 2), a.offset(11, 2));
        assert_ne!(a.offset(10, 2), TexelSampler::new(4, 2).offset(10, 2));
    }
}
